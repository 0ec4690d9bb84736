"""Every number the shaders share with Python, as the #defines ShaderSource puts after #version.

A shader names these and never spells them out (tests/test_shader_constants.py fails if one does), so
a grid size, an array length, a layer bit, a noise channel or a buffer binding is changed in one place.
"""

from __future__ import annotations

from functools import cache

from ..core.chunks import AGREE_EDGE_SHIFT, AGREE_FACE_SHIFT, TRANSITION_FACE_BITS
from ..core.edits import (
    ADD,
    BOX,
    CAPSULE,
    FLATTEN,
    ROUGH_OCTAVE_GAIN,
    ROUGH_OCTAVE_SCALE,
    ROUGH_SEED_STEP,
    SPHERE,
    SUBTRACT,
)
from . import mc_tables as mc
from . import transvoxel_tables as tv
from .edge_clamp import T_MAX, T_MIN, WELL_SHAPED_T_MAX, WELL_SHAPED_T_MIN
from .layout import APRON_POINTS, CELLS, GRID, GRID_POINTS, GRID_ROWS, ROWS, SAMPLE_COUNT, SAMPLES
from .noise_params import (
    CAVE,
    CHANNELS,
    CONTINENT,
    CRATER,
    CRATER_FIELDS,
    FLAG_CAVES,
    FLAG_CONTINENTS,
    FLAG_CRATERS,
    FLAG_EROSION,
    FLAG_RIDGES,
    FLAG_TERRACES,
    FLAG_WARP,
    MAX_OCTAVES,
    SEED_CAVE,
    SEED_CONTINENT,
    SEED_CRATER,
    SEED_WARP,
    SEEDS,
    WARP,
)
from .reference_edits import CORNER_UNIT
from .reference_transvoxel import COARSE, COARSE_SLOTS, TRANSITION_WIDTH

# Work-group size of the passes whose size the shaders fix (prefix sums over a work group, indirect
# dispatches, one group per chunk for the transition cells).
GROUP_SIZE = 64

# The density pass's edit variants (the EDITS define; 0: no edit code): the batch's edit records in a
# uniform block (llvmpipe loads a storage buffer lane by lane, see params.glsl) of MAX_UNIFORM_EDITS
# records (a define from compute_passes.py: what the driver's block size holds), or in a storage buffer when
# the batch's chunks touch more.
EDITS_UNIFORM, EDITS_STORAGE = 1, 2

# Uniform-block and storage-buffer binding points, by the buffer's name in compute_passes.py.
UNIFORM_BINDINGS = {"params": 0, "tables": 1, "edit_block": 2, "edit_chunks": 3}
# Chunks a batch may hold (GeneratorSettings.batch_chunks at most): each has one ivec4 in the EditChunks
# uniform block, 16 KB, what every GL 4.3 driver allows. A span of grid offsets (-1..GRID-2) packs into
# 30 bits, five per coordinate, lo xyz then hi xyz.
MAX_EDIT_CHUNKS = 1024
SPAN_BITS = 5
STORAGE_BINDINGS = {
    "chunks": 1,
    "density": 2,
    "sample_info": 3,
    "row_sums": 4,
    "meta": 5,
    "vertices": 7,
    "indices": 8,
    "sample_first": 9,
    "vertex_items": 10,
    "cell_items": 11,
    "signs": 12,
    "transition_masks": 13,
    "transition_meta": 14,
    "transition_slots": 15,
    "transition_tables": 16,
    "transition_vertices": 17,
    "transition_indices": 18,
    "transition_vertex_slots": 19,
    "edits": 20,
    "edit_indices": 21,

}


def _glsl_float(value) -> str:
    text = repr(float(value))
    if float(text) != float(value) or float(value) != float(type(value)(value)):
        raise ValueError(f"{value!r} has no exact decimal form")
    return text


@cache
def shader_constants() -> dict[str, str]:
    """NAME -> GLSL literal, for every constant a shader may name."""
    unsigned = {
        "CELLS": CELLS, "SAMPLES": SAMPLES, "GRID": GRID, "GRID_POINTS": GRID_POINTS, "GRID_ROWS": GRID_ROWS,
        "ROWS": ROWS, "SAMPLE_COUNT": SAMPLE_COUNT, "APRON_POINTS": APRON_POINTS, "COARSE": COARSE,
        "COARSE_SLOTS": COARSE_SLOTS,
        "GROUP_SIZE": GROUP_SIZE, "AGREE_FACE_SHIFT": AGREE_FACE_SHIFT, "AGREE_EDGE_SHIFT": AGREE_EDGE_SHIFT,
        "TRANSITION_FACE_BITS": TRANSITION_FACE_BITS, "EDIT_ROUGH_SEED_STEP": ROUGH_SEED_STEP,
    }
    signed = {
        "MAX_OCTAVES": MAX_OCTAVES, "CHANNELS": CHANNELS, "SEEDS": SEEDS,
        "CONTINENT": CONTINENT, "WARP": WARP, "CAVE": CAVE, "CRATER": CRATER,
        "CRATER_FIELDS": CRATER_FIELDS,
        "SEED_CONTINENT": SEED_CONTINENT, "SEED_WARP": SEED_WARP, "SEED_CAVE": SEED_CAVE, "SEED_CRATER": SEED_CRATER,
        "FLAG_CONTINENTS": FLAG_CONTINENTS, "FLAG_RIDGES": FLAG_RIDGES, "FLAG_WARP": FLAG_WARP,
        "FLAG_TERRACES": FLAG_TERRACES, "FLAG_CAVES": FLAG_CAVES, "FLAG_EROSION": FLAG_EROSION,
        "FLAG_CRATERS": FLAG_CRATERS,
        "MC_CASES": len(mc.TRI_TABLE), "MC_TRIANGLE_SLOTS": mc.TRI_TABLE.shape[1], "CUBE_CORNERS": len(mc.CORNERS),
        "CUBE_EDGES": len(mc.EDGES), "TRANSITION_CASES": len(tv.TRANSITION_COUNT),
        "TRANSITION_TABLE_INTS": tv.TRANSITION_TABLE.size, "TRANSITION_EDGES": len(tv.TEDGE_START),
        "EDIT_ADD": ADD, "EDIT_SUBTRACT": SUBTRACT, "EDIT_FLATTEN": FLATTEN,
        "EDITS_UNIFORM": EDITS_UNIFORM, "EDITS_STORAGE": EDITS_STORAGE,
        "MAX_EDIT_CHUNKS": MAX_EDIT_CHUNKS, "SPAN_BITS": SPAN_BITS,
        "EDIT_SPHERE": SPHERE, "EDIT_BOX": BOX, "EDIT_CAPSULE": CAPSULE,
    }
    out = {name: f"{int(v)}u" for name, v in unsigned.items()}
    out.update({name: str(int(v)) for name, v in signed.items()})
    out.update({"T_MIN": _glsl_float(T_MIN), "T_MAX": _glsl_float(T_MAX),
                "WELL_SHAPED_T_MIN": _glsl_float(WELL_SHAPED_T_MIN),
                "WELL_SHAPED_T_MAX": _glsl_float(WELL_SHAPED_T_MAX),
                "TRANSITION_WIDTH": _glsl_float(TRANSITION_WIDTH),
                "EDIT_ROUGH_OCTAVE_GAIN": _glsl_float(ROUGH_OCTAVE_GAIN),
                "EDIT_ROUGH_OCTAVE_SCALE": _glsl_float(ROUGH_OCTAVE_SCALE),
                "EDIT_CORNER_UNIT": _glsl_float(CORNER_UNIT)})
    out.update({f"BINDING_{name.upper()}": str(b) for name, b in UNIFORM_BINDINGS.items()})
    out.update({f"BINDING_{name.upper()}": str(b) for name, b in STORAGE_BINDINGS.items()})
    return out

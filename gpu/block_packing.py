"""The bytes the compute passes read, laid out as GLSL lays them out: the Params block (std140), the
edits' records (edits.glsl), the marching-cubes and transition tables. Shared by the OpenGL and WebGPU
backends, which run the same passes."""

from __future__ import annotations

import hashlib
from functools import lru_cache

import numpy as np

from ..core.edits import Edits
from ..core.settings import PlanetSettings
from . import mc_tables as mc
from . import transvoxel_tables as tv
from .noise_params import PARAMS_BLOCK, NoiseParams, noise_params


def packed_params(planet: PlanetSettings) -> bytes:
    """The Params block for a planet (every batch needs it twice). The edits are not in it: a new edit
    list packs nothing again, and keeps the planet's settings id (and so its cached grids)."""
    return packed_base_params(planet.base)


@lru_cache(maxsize=16)
def packed_base_params(base: PlanetSettings) -> bytes:
    return pack_params(noise_params(base))


EDIT_RECORD_INTS = 40  # one Edit of edits.glsl (std140 and std430 alike): two ivec4, eight vec4


@lru_cache(maxsize=4)
def pack_edit_records(edits: Edits, voxel_size: float) -> np.ndarray:
    """Every edit as an Edit struct of edits.glsl: uint32 [n, EDIT_RECORD_INTS], from edits.records()
    (the float32 values both backends apply). A batch uploads the rows its chunks touch."""
    rec = edits.records(voxel_size)
    n = len(edits)
    out = np.zeros((n, EDIT_RECORD_INTS), dtype="<u4")
    ints, floats = out.view("<i4"), out.view("<f4")
    limit = 2**31 - 1
    ints[:, 0:3] = np.clip(rec["anchor"], -limit, limit)  # beyond: never touches a chunk the GPU addresses
    ints[:, 3] = rec["op"]
    ints[:, 4] = rec["shape"]
    ints[:, 5] = rec["rough_seed"].view("<i4")
    frame = rec["frame"]
    for start, xyz, w in ((8, rec["offset"], "radius"), (12, rec["end"], "inv_len2"), (16, frame[:, 0], "strength"),
                          (20, frame[:, 1], "blend"), (24, frame[:, 2], "inv_blend")):
        floats[:, start:start + 3] = xyz
        floats[:, start + 3] = rec[w]
    floats[:, 28] = rec["fade_start"]
    floats[:, 29] = rec["fade_end"]
    floats[:, 30] = rec["inv_fade"]
    floats[:, 31] = rec["rough_amplitude"]
    floats[:, 32:35] = rec["box_lo"]
    floats[:, 35] = rec["rough_scale"]
    floats[:, 36:39] = rec["box_hi"]
    out.flags.writeable = False
    return out


def edit_digest(edits: Edits, indices: np.ndarray) -> bytes:
    """What a chunk's density depends on besides the terrain: the rows of the edits that touch it, in
    order (b"" for none, so an untouched chunk keeps the key it had before any edit)."""
    if not len(indices):
        return b""
    return hashlib.blake2b(edits.array[indices].tobytes(), digest_size=16).digest()


_STD140_SCALARS = {"double": "<f8", "float": "<f4", "int": "<i4", "uint": "<u4"}


def pack_params(p: NoiseParams) -> bytes:
    """The Params uniform block (noise_params.PARAMS_BLOCK), laid out as std140 does: a scalar at a
    multiple of its size, an array from a 16-byte boundary with each element in a 16-byte slot."""
    out = bytearray()
    for kind, name, length in PARAMS_BLOCK:
        value = getattr(p, name) if hasattr(p, name) else p.layer[name]
        dtype = np.dtype(_STD140_SCALARS[kind])
        align = 16 if length else dtype.itemsize
        out += bytes(-len(out) % align)
        if length:
            slots = np.zeros((length, 16 // dtype.itemsize), dtype=dtype)
            slots[:, 0] = value
            out += slots.tobytes()
        else:
            out += np.array(value, dtype=dtype).tobytes()
    return bytes(out)


def pack_tables() -> bytes:
    """The Tables uniform block of mc_tables.glsl: the triangle table as bytes (edge + 1), the counts."""
    return (mc.TRI_TABLE.astype(np.int64) + 1).astype(np.uint8).tobytes() + mc.TRI_COUNT.astype("<i4").tobytes()


def pack_transition_tables() -> bytes:
    return tv.TRANSITION_TABLE.astype("<i4").tobytes() + tv.TRANSITION_COUNT.astype("<i4").tobytes()

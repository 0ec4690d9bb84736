"""Where a planet's sculpt edits live in the .blend, and the brush's settings.

The edits are one double-array ID property (the packed float64 rows of core.edits, read back through
the buffer protocol) inside the planet's own property group, beside their digest and the stroke
boundaries, so undo, save, append and duplicate carry them like any other setting, ten thousand
edits are under a megabyte written in a millisecond, and the Custom Properties panel, which skips
RNA-defined groups, never tries to draw them. (A bytes property would not do: Blender cuts its
strings at a NUL byte on some paths, and packed floats are full of them.) Decoded lists
are kept by digest, so reading the settings of an unchanged planet costs one short string lookup.
"""

from __future__ import annotations

import numpy as np
from bpy.props import EnumProperty, FloatProperty
from bpy.types import PropertyGroup

from ..core.edits import EDIT_COLUMNS, NO_EDITS, OLD_EDIT_COLUMNS, OPS, SHAPES, Edits

EDITS_KEY, DIGEST_KEY, STROKES_KEY, COLUMNS_KEY = "edits", "edits_digest", "edit_strokes", "edit_columns"
_decoded: dict[str, Edits] = {}  # digest -> the list, for the last few lists read or written
_KEPT = 8


def stored_edits(props) -> Edits:
    """The planet's edits (props: its PlanetProperties)."""
    digest = props.get(DIGEST_KEY)
    if not digest:
        return NO_EDITS
    edits = _decoded.get(digest)
    if edits is None:
        data = props.get(EDITS_KEY)
        edits = NO_EDITS if data is None else Edits(_rows(np.frombuffer(memoryview(data), dtype=np.float64),
                                                          int(props.get(COLUMNS_KEY, OLD_EDIT_COLUMNS))))
        _remember(edits)
        _decoded[digest] = edits  # an older file's digest is of its shorter rows
    return edits


def _rows(values: np.ndarray, columns: int) -> np.ndarray:
    """Stored values as rows of today's columns: a file's older, shorter rows get the newer columns'
    defaults (0: no roughness)."""
    rows = values.reshape(-1, columns)
    if columns < len(EDIT_COLUMNS):
        rows = np.concatenate([rows, np.zeros((len(rows), len(EDIT_COLUMNS) - columns))], axis=1)
    return rows


def stored_strokes(props) -> np.ndarray:
    """int64 [n]: after which edit each stroke ends (a stamp is a stroke of one)."""
    data = props.get(STROKES_KEY)
    if data is None:
        return np.zeros(0, dtype=np.int64)
    return np.frombuffer(memoryview(data), dtype=np.int32).astype(np.int64)


def store_edits(props, edits: Edits, strokes: np.ndarray) -> None:
    """Replace the planet's edits and stroke boundaries (every stroke end within the list)."""
    strokes = np.asarray(strokes, dtype=np.int64)
    strokes = strokes[(strokes > 0) & (strokes <= len(edits))]
    for key in (EDITS_KEY, STROKES_KEY, DIGEST_KEY, COLUMNS_KEY):
        # Deleted first: assigning a buffer to an existing array property keeps its old length and
        # writes past it (bpy 4.5 to 5.3), which corrupts the heap.
        if key in props:
            del props[key]
    if len(edits):
        props[EDITS_KEY] = edits.array.ravel()
        props[COLUMNS_KEY] = len(EDIT_COLUMNS)
        props[STROKES_KEY] = strokes.astype(np.int32) if len(strokes) else np.array([len(edits)], np.int32)
        props[DIGEST_KEY] = edits.digest
    _remember(edits)


def _remember(edits: Edits) -> None:
    _decoded[edits.digest] = edits
    while len(_decoded) > _KEPT:
        del _decoded[next(iter(_decoded))]


OP_ITEMS = [("ADD", "Raise", "Add solid ground inside the shape", "ADD", 0),
            ("SUBTRACT", "Dig", "Carve the shape out of the ground (hold Ctrl while sculpting)", "REMOVE", 1),
            ("FLATTEN", "Flatten", "Level the ground inside the sphere to the plane across its local up",
             "IPO_LINEAR", 2)]
SHAPE_ITEMS = [("SPHERE", "Sphere", "A ball"), ("BOX", "Box", "A cube aligned to the local up"),
               ("CAPSULE", "Capsule", "A rounded segment: a tunnel or a ridge (its end is the second point)")]
assert [i[0] for i in OP_ITEMS] == list(OPS) and [i[0] for i in SHAPE_ITEMS] == list(SHAPES)


class PlanetBrushSettings(PropertyGroup):
    """The sculpt brush and stamp settings of a scene (Scene.planet_brush), like Blender's tool settings."""

    mode: EnumProperty(name="Mode", items=OP_ITEMS, default="ADD")
    shape: EnumProperty(name="Shape", items=SHAPE_ITEMS, default="SPHERE")
    radius: FloatProperty(name="Radius", description="Size of each stamp, in the planet's units",
                          default=40.0, min=1e-3, soft_min=1.0, soft_max=2000.0, unit="LENGTH")
    strength: FloatProperty(name="Strength", description="How far each stamp goes: 1 is the whole shape",
                            default=1.0, min=0.01, max=1.0, subtype="FACTOR")
    blend: FloatProperty(name="Blend", description="Width over which the shape melds into the ground",
                         default=8.0, min=0.0, soft_max=200.0, unit="LENGTH")
    roughness: FloatProperty(name="Roughness", description="Noise on the shape's surface: a raise reads as "
                             "a hill, a dig as a crater with an uneven rim (0: smooth)", default=0.0, min=0.0,
                             max=1.0, subtype="FACTOR")
    spacing: FloatProperty(name="Spacing", description="Distance between a stroke's stamps, as a share of "
                           "the radius", default=0.35, min=0.05, max=4.0, subtype="FACTOR")

"""Chunks outside the surface band that sculpt edits can give surface: a raise above the band's outer
radius, a dig below its inner radius, a flatten either way. The planner and the bake tilings add them
to the band's chunks, so an edit shows wherever it reaches.

An edit's box that lies wholly inside the band's radii adds nothing: every chunk meeting it meets the
band. A raise adds solid, which makes surface only where there was air (above the band); a dig only
where there was solid (below it). Each level's extra chunks depend on the edits alone, not the viewer,
so they are made once per edit list and level.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ..core.chunks import CHUNK_CELLS
from ..core.edits import ADD, COLUMN, EDIT_COLUMNS, SUBTRACT, Edits, lattice_boxes, shape_reaches

_EMPTY = np.zeros((0, 3), dtype=np.int64)


def _corner_distances(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Nearest and farthest distance from the origin to each box [lo, hi] (rows)."""
    near = np.maximum(np.maximum(lo, -hi), 0.0)
    far = np.maximum(np.abs(lo), np.abs(hi))
    return np.sqrt((near * near).sum(axis=1)), np.sqrt((far * far).sum(axis=1))


def protruding(edits: Edits, voxel_size: float, r_in: float, r_out: float) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) lattice boxes of the edits that can make surface outside the band r_in..r_out."""
    lo, hi, _ = _protruding(edits, voxel_size, r_in, r_out)
    return lo, hi


def _protruding(edits: Edits, voxel_size: float, r_in: float, r_out: float):
    """protruding() and the edits' rows."""
    if not len(edits):
        return _EMPTY.astype(float), _EMPTY.astype(float), np.zeros((0, len(EDIT_COLUMNS)))
    lo, hi = lattice_boxes(edits, voxel_size)
    near, far = _corner_distances(lo, hi)
    op = edits.array[:, COLUMN["op"]]
    keep = np.where(op == ADD, far > r_out, np.where(op == SUBTRACT, near < r_in, (far > r_out) | (near < r_in)))
    return lo[keep], hi[keep], edits.array[keep]


def reach(edits: Edits, voxel_size: float, r_in: float, r_out: float) -> float:
    """The farthest an edit can make surface from the centre (lattice units), at least r_out."""
    lo, hi = protruding(edits, voxel_size, r_in, r_out)
    return max(r_out, float(_corner_distances(lo, hi)[1].max())) if len(lo) else r_out


@lru_cache(maxsize=32)  # a new stamp is a new list: a few lists times the levels asked
def extra_chunks(edits: Edits, voxel_size: float, level: int, r_in: float, r_out: float) -> np.ndarray:
    """int64 [n, 3]: chunk coordinates of `level` whose closed box meets a protruding edit's box, sorted
    and unique. Some meet the band too; the caller merges them with the band's chunks."""
    lo, hi, rows = _protruding(edits, voxel_size, r_in, r_out)
    if not len(lo):
        return _EMPTY
    s = float(CHUNK_CELLS << level)
    first = np.ceil(lo / s).astype(np.int64) - 1  # closed boxes: a chunk ending exactly at lo meets it
    last = np.floor(hi / s).astype(np.int64)
    counts = last - first + 1
    per_edit = counts.prod(axis=1)
    edit = np.repeat(np.arange(len(first)), per_edit)
    i = np.arange(edit.size) - (np.cumsum(per_edit) - per_edit)[edit]  # index inside the edit's range
    cx, cy = counts[edit, 0], counts[edit, 1]
    chunks = first[edit] + np.stack([i % cx, (i // cx) % cy, i // (cx * cy)], axis=1)
    # Only the chunks the shape itself reaches, not the corners of its box.
    box_lo = chunks * (s * voxel_size)
    reached = shape_reaches(rows[edit], voxel_size, box_lo, box_lo + s * voxel_size)
    return np.unique(chunks[reached], axis=0)


def with_edit_chunks(levels: np.ndarray, xyz: np.ndarray, extras: list[tuple[int, np.ndarray]]) -> tuple:
    """The band's (levels, xyz) with each level's extra chunks added, each chunk once, grouped by level."""
    extras = [(level, c) for level, c in extras if len(c)]
    if not extras:
        return levels, xyz
    rows = np.concatenate([np.column_stack([levels, xyz])]
                          + [np.column_stack([np.full(len(c), level, dtype=np.int64), c]) for level, c in extras])
    rows = np.unique(rows, axis=0)
    return rows[:, 0].copy(), rows[:, 1:].copy()


def in_box(chunks: np.ndarray, lo, hi, hole_lo=(0, 0, 0), hole_hi=(0, 0, 0)) -> np.ndarray:
    """The chunks with lo <= c < hi on every axis and outside the hole [hole_lo, hole_hi)."""
    if not len(chunks):
        return chunks
    inside = ((chunks >= np.array(lo)) & (chunks < np.array(hi))).all(axis=1)
    in_hole = ((chunks >= np.array(hole_lo)) & (chunks < np.array(hole_hi))).all(axis=1)
    return chunks[inside & ~in_hole]

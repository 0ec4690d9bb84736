"""Enumerate the chunks that can hold surface, column by column, without visiting empty space.

A chunk can hold surface only if its closed AABB meets the shell inner_radius <= |p| <= outer_radius.
For each (x, y) column that test reduces to one z-interval (outer sphere) minus one z-interval (inner
sphere), solved analytically, so the cost follows the number of kept chunks, not the cube volume. All
levels are processed in one vectorised pass: per-level numpy calls would dominate the run time.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ..core.chunks import CHUNK_CELLS

_EMPTY = np.zeros(0, dtype=np.int64)


class Box(NamedTuple):
    """Chunks lo <= c < hi of one level, minus the hole box [hole_lo, hole_hi) (may be empty)."""

    level: int
    lo: tuple[int, int, int]
    hi: tuple[int, int, int]
    hole_lo: tuple[int, int, int] = (0, 0, 0)
    hole_hi: tuple[int, int, int] = (0, 0, 0)


def planet_range(level: int, r_out: float) -> tuple[int, int]:
    """Inclusive chunk-coordinate range whose closed chunks touch [-r_out, r_out] (lattice units)."""
    s = CHUNK_CELLS << level
    return math.ceil(-r_out / s) - 1, math.floor(r_out / s)


def _axis_distances(lo: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Squared nearest and farthest distance from 0 to each closed interval [lo, lo + s]."""
    hi = lo + s
    near = np.maximum(np.maximum(lo, -hi), 0.0)
    far = np.maximum(np.abs(lo), np.abs(hi))
    return near * near, far * far


def band_chunks(boxes: list[Box], r_in: float, r_out: float) -> tuple[np.ndarray, np.ndarray]:
    """Chunks of the boxes whose closed AABB meets the shell r_in <= |p| <= r_out (lattice units,
    margins already applied by the caller).

    Returns (levels (n,), xyz (n, 3)) as int64, grouped by box in order. The caller clips each box to
    the planet's range first, so every coordinate is small enough for int64 and exact in float64.
    """
    boxes = [b for b in boxes if all(h > lo for lo, h in zip(b.lo, b.hi))]
    if not boxes:
        return _EMPTY, _EMPTY.reshape(0, 3)
    p = np.array([(b.level, *b.lo, *b.hi, *b.hole_lo, *b.hole_hi) for b in boxes], dtype=np.int64)
    level, x0, y0, z0, x1, y1, z1 = p[:, :7].T
    ny = y1 - y0
    ncols = (x1 - x0) * ny
    # Column c of box b: x = x0 + i // ny, y = y0 + i % ny, with i its index inside the box.
    box = np.repeat(np.arange(len(boxes)), ncols)
    i = np.arange(box.size) - (np.cumsum(ncols) - ncols)[box]
    x = x0[box] + i // ny[box]
    y = y0[box] + i % ny[box]
    s = (np.int64(CHUNK_CELLS) << level).astype(np.float64)[box]
    nx2, fx2 = _axis_distances(x * s, s)
    ny2, fy2 = _axis_distances(y * s, s)

    # Outer sphere: keep z whose interval meets [-t, t], t = sqrt(r_out^2 - near^2), in chunks.
    t2 = r_out * r_out - (nx2 + ny2)
    t = np.sqrt(np.maximum(t2, 0.0)) / s
    zlo = np.maximum(np.ceil(-t) - 1.0, z0[box])
    zhi = np.minimum(np.floor(t), z1[box] - 1)
    counts = np.where(t2 < 0.0, 0, np.maximum(zhi - zlo + 1.0, 0.0)).astype(np.int64)
    total = int(counts.sum())
    if total == 0:
        return _EMPTY, _EMPTY.reshape(0, 3)

    # Inner sphere: drop z whose interval lies strictly inside (-w, w), w = sqrt(r_in^2 - far^2).
    w = np.sqrt(np.maximum(r_in * r_in - (fx2 + fy2), 0.0)) / s
    elo = (np.floor(-w) + 1.0).astype(np.int64)
    ehi = (np.ceil(w) - 2.0).astype(np.int64)

    hx0, hy0, hz0, hx1, hy1, hz1 = p[:, 7:].T
    bb = box
    in_hole_col = (x >= hx0[bb]) & (x < hx1[bb]) & (y >= hy0[bb]) & (y < hy1[bb])

    col = np.repeat(np.arange(counts.size), counts)
    z = zlo.astype(np.int64)[col] + (np.arange(total) - (np.cumsum(counts) - counts)[col])
    keep = (z < elo[col]) | (z > ehi[col])
    cb = bb[col]
    keep &= ~(in_hole_col[col] & (z >= hz0[cb]) & (z < hz1[cb]))
    col = col[keep]
    return level[bb[col]], np.stack((x[col], y[col], z[keep]), axis=1)

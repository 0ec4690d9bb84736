"""Sculpt edits applied to a density grid in numpy: the oracle for edits.glsl and the CPU fallback.

core/edits.py states what an edit does; this mirrors edits.glsl operation by operation in float32, so
the two backends agree bit for bit on llvmpipe.
"""

from __future__ import annotations

import numpy as np

from ..core.edits import ADD, BOX, CAPSULE, FLATTEN, ROUGH_OCTAVE_GAIN, ROUGH_OCTAVE_SCALE, ROUGH_SEED_STEP, SUBTRACT
from .reference_density import corner_hash

F0, F1, QUARTER, THREE, TWO = (np.float32(v) for v in (0.0, 1.0, 0.25, 3.0, 2.0))
CORNER_UNIT = np.float32(2.0**-23)  # a corner hash's top 24 bits to [0, 2), then less 1: [-1, 1)


def _length(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
    return np.sqrt(x * x + y * y + z * z)


def _dot(x, y, z, v: np.ndarray) -> np.ndarray:
    return x * v[0] + y * v[1] + z * v[2]


def smooth_min(a: np.ndarray, b: np.ndarray, blend: np.float32, inv_blend: np.float32) -> np.ndarray:
    """Polynomial smooth minimum of width `blend` (the plain minimum where blend is 0)."""
    if inv_blend == F0:
        return np.minimum(a, b)
    h = np.maximum(blend - np.abs(a - b), F0) * inv_blend
    return np.minimum(a, b) - h * h * blend * QUARTER


def shape_distance(rec: dict, i: int, x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Signed distance (float32) from points relative to edit i's centre to its shape."""
    radius = rec["radius"][i]
    shape = rec["shape"][i]
    if shape == BOX:
        u, v, w = rec["frame"][i]
        qx = np.abs(_dot(x, y, z, u)) - radius
        qy = np.abs(_dot(x, y, z, v)) - radius
        qz = np.abs(_dot(x, y, z, w)) - radius
        outside = _length(np.maximum(qx, F0), np.maximum(qy, F0), np.maximum(qz, F0))
        distance = outside + np.minimum(np.maximum(qx, np.maximum(qy, qz)), F0)
    elif shape == CAPSULE:
        e = rec["end"][i]
        t = np.clip(_dot(x, y, z, e) * rec["inv_len2"][i], F0, F1)
        distance = _length(x - e[0] * t, y - e[1] * t, z - e[2] * t) - radius
    else:
        distance = _length(x, y, z) - radius
    amplitude = rec["rough_amplitude"][i]
    if amplitude == F0:
        return distance
    scale = rec["rough_scale"][i]
    return distance - amplitude * rough_noise(x * scale, y * scale, z * scale, rec["rough_seed"][i])


def value_noise(x: np.ndarray, y: np.ndarray, z: np.ndarray, seed: np.uint32) -> np.ndarray:
    """Trilinear value noise in [-1, 1) of float32 points (in cells), as edits.glsl rough_value."""
    cells, weights = [], []
    for q in (x, y, z):
        c = np.floor(q)
        f = q - c
        cells.append(c.astype(np.int64))
        weights.append(f * f * (THREE - TWO * f))
    corner = []
    for k in range(8):
        cell = np.stack([cells[a] + ((k >> a) & 1) for a in range(3)], axis=-1)
        h = corner_hash((cell & 0xFFFFFFFF).astype(np.uint32), np.uint32(seed))
        corner.append((h >> np.uint32(8)).astype(np.float32) * CORNER_UNIT - F1)
    sx, sy, sz = weights
    x00 = corner[0] + (corner[1] - corner[0]) * sx
    x10 = corner[2] + (corner[3] - corner[2]) * sx
    x01 = corner[4] + (corner[5] - corner[4]) * sx
    x11 = corner[6] + (corner[7] - corner[6]) * sx
    y0 = x00 + (x10 - x00) * sy
    y1 = x01 + (x11 - x01) * sy
    return y0 + (y1 - y0) * sz


def rough_noise(x: np.ndarray, y: np.ndarray, z: np.ndarray, seed: np.uint32) -> np.ndarray:
    """A roughness's two octaves (core/edits.py): the first, and half of one at twice the frequency."""
    gain, octave = np.float32(ROUGH_OCTAVE_GAIN), np.float32(ROUGH_OCTAVE_SCALE)
    second = value_noise(x * octave, y * octave, z * octave, np.uint32(seed) ^ np.uint32(ROUGH_SEED_STEP))
    return value_noise(x, y, z, seed) + gain * second


def near_edits(lattice: np.ndarray, rec: dict, indices, voxel_size: float, steps: float,
               above: np.ndarray) -> np.ndarray:
    """Whether each lattice point lies within `steps` voxels of the box of one of the edits `indices`
    that can make surface on its side of the band (float32, as edits.glsl): the shell skip must not
    give such a sample the band's distance. A raise only adds solid, so it makes no surface below the
    band; a dig only takes solid away, so none above it. above: per point, whether it is above the band
    (the caller asks only about points beyond the band's margin)."""
    vs = np.float32(voxel_size)
    margin = np.float32(steps) * vs
    near = np.zeros(lattice.shape[:-1], dtype=bool)
    for i in indices:
        rel = (lattice - rec["anchor"][i]).astype(np.float32) * vs
        lo, hi = rec["box_lo"][i] - margin, rec["box_hi"][i] + margin
        inside = np.ones(near.shape, dtype=bool)
        for k in range(3):
            x = rel[..., k] - rec["offset"][i][k]
            inside &= (x >= lo[k]) & (x <= hi[k])
        side = ~above if rec["op"][i] == SUBTRACT else above if rec["op"][i] == ADD else True
        near |= inside & side
    return near


def apply_edits(lattice: np.ndarray, d: np.ndarray, rec: dict, indices, voxel_size: float) -> np.ndarray:
    """The density after the edits `indices` (in order) at integer lattice points (int64 [..., 3])."""
    vs = np.float32(voxel_size)
    d = d.astype(np.float32, copy=True)
    for i in indices:
        rel = (lattice - rec["anchor"][i]).astype(np.float32) * vs
        x, y, z = (rel[..., k] - rec["offset"][i][k] for k in range(3))
        lo, hi = rec["box_lo"][i], rec["box_hi"][i]
        inside = (x >= lo[0]) & (x <= hi[0]) & (y >= lo[1]) & (y <= hi[1]) & (z >= lo[2]) & (z <= hi[2])
        if not inside.any():
            continue
        shape = shape_distance(rec, i, x, y, z)
        op = rec["op"][i]
        if op == ADD:
            target = smooth_min(d, shape, rec["blend"][i], rec["inv_blend"][i])
        elif op == SUBTRACT:
            target = -smooth_min(-d, shape, rec["blend"][i], rec["inv_blend"][i])
        else:
            assert op == FLATTEN
            target = _dot(x, y, z, rec["frame"][i][2])  # height above the plane across the local up
        t = np.clip((shape - rec["fade_start"][i]) * rec["inv_fade"][i], F0, F1)
        w = rec["strength"][i] * (F1 - t * t * (THREE - TWO * t))
        d = np.where(inside & (shape < rec["fade_end"][i]), (F1 - w) * d + w * target, d)
    return d

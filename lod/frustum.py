"""Optional view-frustum culling: drop chunks whose AABB lies entirely outside one of the planes.

Planes are (a, b, c, d) in planet space, with a*x + b*y + c*z + d >= 0 inside. The test is the usual
positive-vertex test per plane; it is conservative (a chunk straddling two planes' outsides near a
frustum corner is kept), which can only cost an extra chunk, never a hole.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np

from ..core.chunks import CHUNK_CELLS

# Keep a chunk whose positive vertex is outside by less than this fraction of the plane's magnitudes.
_PLANE_MARGIN = 1e-9


def as_planes(frustum: Iterable[Sequence[float]]) -> np.ndarray:
    """Frustum planes as a (k, 4) float64 array; rejects anything that is not finite 4-vectors."""
    planes = np.asarray([tuple(float(v) for v in p) for p in frustum], dtype=np.float64)
    if planes.size == 0:
        return planes.reshape(0, 4)
    if planes.ndim != 2 or planes.shape[1] != 4 or not np.isfinite(planes).all():
        raise ValueError("frustum must be a sequence of finite (a, b, c, d) planes")
    return planes


def inside_mask(levels: np.ndarray, xyz: np.ndarray, planes: np.ndarray, voxel_size: float) -> np.ndarray:
    """Boolean mask of chunks (levels (n,), chunk coords xyz (n, 3)) not fully outside any plane."""
    keep = np.ones(levels.shape[0], dtype=bool)
    if planes.shape[0] == 0 or levels.shape[0] == 0:
        return keep
    size = (CHUNK_CELLS * voxel_size) * np.ldexp(1.0, levels.astype(np.int64))  # edge in Blender units
    lo = xyz.astype(np.float64) * size[:, None]
    for a, b, c, d in planes:
        n = np.array([a, b, c])
        positive = lo + size[:, None] * (n > 0)  # the AABB corner farthest along the plane normal
        value = positive @ n + d
        slack = _PLANE_MARGIN * (np.abs(positive) @ np.abs(n) + abs(d))
        keep &= value >= -slack
    return keep

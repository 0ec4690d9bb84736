"""Where a marching-cubes crossing may lie along its lattice edge: one clamp shared by the regular cells
(reference_mc.py), the transition cells (reference_transvoxel.py) and the shaders (shader_constants.py)."""

from __future__ import annotations

import numpy as np

# Where a crossing may lie along its edge, as a share of the edge: T_MIN keeps vertices off samples (a
# density of exactly 0 would put several edge vertices on one point and leave zero-area, non-manifold
# triangles behind). With well-shaped triangles (PlanetSettings.well_shaped_triangles) crossings keep
# WELL_SHAPED_T_MIN from either end: three points strictly inside three edges of a cube are never
# collinear, and the further inside, the wider a triangle's smallest angle. 7/64: much nearer the ends,
# the shortest edges make angles under 5 degrees again; much further in, the surface gains area
# (docs/performance.md, Triangles).
T_MIN = np.float32(1.0 / 1024.0)
T_MAX = np.float32(1.0) - T_MIN
WELL_SHAPED_T_MIN = np.float32(7.0 / 64.0)
WELL_SHAPED_T_MAX = np.float32(1.0) - WELL_SHAPED_T_MIN


def edge_clamp(well_shaped: bool) -> tuple[np.float32, np.float32]:
    """(lowest, highest) share of its edge at which a crossing may lie."""
    return (WELL_SHAPED_T_MIN, WELL_SHAPED_T_MAX) if well_shaped else (T_MIN, T_MAX)

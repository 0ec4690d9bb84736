"""Per-vertex surface attributes the material reads; stored on the mesh so they survive baking."""

from __future__ import annotations

import numpy as np

from .settings import PlanetSettings

GRID_TOLERANCE = 1e-3  # share of a cell within which a coordinate counts as on a grid line


def surface_height_slope(planet_positions: np.ndarray, normals: np.ndarray, planet: PlanetSettings,
                         cell_sizes: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(height, slope) per vertex, float32, from planet-space positions (float64 (V, 3)) and normals.

    height: 0 at sea level (the radius), 1 at the highest the terrain can reach. slope: the angle in
    radians between the normal and radial up (0 on flat ground). One distance per vertex serves both
    (region writes make these for every new chunk).

    cell_sizes: per vertex, the Blender units between its chunk's samples. A vertex on a cell edge then
    takes its height from the edge's two ends, as the density interpolated between them (the sphere's
    distance is |p| - radius at each end): the straight edge cuts inside the sphere by up to a cell's
    square over eight radii, which on a coarse chunk is much of the relief, and would move the snow line
    and the shore as a chunk changes level."""
    p = planet_positions
    r = np.sqrt(np.einsum("ij,ij->i", p, p))
    if cell_sizes is not None:
        r = _edge_radius(p, r, np.asarray(cell_sizes, np.float64))
    top = max(planet.noise.elevation_bound, 1e-9)
    height = ((r - planet.radius) / top).astype(np.float32)
    cos = np.einsum("ij,ij->i", p, normals) / np.maximum(r, 1e-12)
    slope = np.arccos(np.clip(cos, -1.0, 1.0).astype(np.float32))
    return height, slope


def _edge_radius(p: np.ndarray, r: np.ndarray, cells: np.ndarray) -> np.ndarray:
    """Per vertex on a cell edge (two coordinates on grid lines of its cell size, one between), the
    distance from the centre interpolated between the edge's ends; others keep `r` (a transition cell's
    vertex moved off the grid)."""
    q = p / cells[:, None]
    low = np.floor(q)
    frac = q - low
    off = np.minimum(frac, 1.0 - frac)  # distance to the nearest grid line, in cells
    axis = np.argmax(off, axis=1)
    rows = np.arange(len(p))
    others = off.copy()
    others[rows, axis] = 0.0
    on_edge = others.max(axis=1) < GRID_TOLERANCE
    t = frac[rows, axis]
    a = np.rint(q)
    a[rows, axis] = low[rows, axis]
    b = a.copy()
    b[rows, axis] += 1.0
    ra = np.linalg.norm(a * cells[:, None], axis=1)
    rb = np.linalg.norm(b * cells[:, None], axis=1)
    return np.where(on_edge, ra + t * (rb - ra), r)

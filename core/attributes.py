"""Per-vertex surface attributes the material reads; stored on the mesh so they survive baking."""

from __future__ import annotations

import numpy as np

from .settings import PlanetSettings


def surface_height_slope(planet_positions: np.ndarray, normals: np.ndarray,
                         planet: PlanetSettings) -> tuple[np.ndarray, np.ndarray]:
    """(height, slope) per vertex, float32, from planet-space positions (float64 (V, 3)) and normals.

    height: 0 at sea level (the radius), 1 at the highest the terrain can reach. slope: the angle in
    radians between the normal and radial up (0 on flat ground). One distance per vertex serves both
    (region writes make these for every new chunk)."""
    p = planet_positions
    r = np.sqrt(np.einsum("ij,ij->i", p, p))
    top = max(planet.noise.elevation_bound, 1e-9)
    height = ((r - planet.radius) / top).astype(np.float32)
    cos = np.einsum("ij,ij->i", p, normals) / np.maximum(r, 1e-12)
    slope = np.arccos(np.clip(cos, -1.0, 1.0).astype(np.float32))
    return height, slope

"""Per-vertex surface attributes the material reads; stored on the mesh so they survive baking."""

from __future__ import annotations

import numpy as np

from .settings import PlanetSettings


def surface_height(positions: np.ndarray, origin: np.ndarray, planet: PlanetSettings) -> np.ndarray:
    """0 at sea level (the radius), 1 at the highest the terrain can reach; float32 per vertex.
    origin: where positions are relative to, (3,) or one per vertex (V, 3)."""
    p = origin + positions.astype(np.float64)
    top = max(planet.noise.elevation_bound, 1e-9)
    return ((np.sqrt(np.einsum("ij,ij->i", p, p)) - planet.radius) / top).astype(np.float32)


def surface_slope(positions: np.ndarray, normals: np.ndarray, origin: np.ndarray) -> np.ndarray:
    """Angle in radians between each vertex normal and radial up (0 on flat ground); float32."""
    p = origin + positions.astype(np.float64)
    up = p / np.maximum(np.linalg.norm(p, axis=1, keepdims=True), 1e-12)
    cos = np.clip(np.einsum("ij,ij->i", up, normals.astype(np.float64)), -1.0, 1.0)
    return np.arccos(cos).astype(np.float32)


def surface_height_slope(planet_positions: np.ndarray, normals: np.ndarray,
                         planet: PlanetSettings) -> tuple[np.ndarray, np.ndarray]:
    """surface_height and surface_slope together from planet-space positions (float64 (V, 3)), sharing
    the one distance per vertex they both need (region writes make these for every new chunk)."""
    p = planet_positions
    r = np.sqrt(np.einsum("ij,ij->i", p, p))
    top = max(planet.noise.elevation_bound, 1e-9)
    height = ((r - planet.radius) / top).astype(np.float32)
    cos = np.einsum("ij,ij->i", p, normals) / np.maximum(r, 1e-12)
    slope = np.arccos(np.clip(cos, -1.0, 1.0).astype(np.float32))
    return height, slope

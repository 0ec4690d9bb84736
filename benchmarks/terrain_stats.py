"""Terrain statistics of a planet's shape: relief, ocean share, and how eroded its slopes look.

relief_ratio: (highest - lowest outermost surface radius) / radius over random directions.
ocean_fraction: the share of directions whose outermost surface lies below radius + sea level.
erosion_slope_ratio: mean slope of the lowest quarter of the land's mesh vertices (by height) over the
mean slope of the highest quarter, with the erosion layer on (plain fBm gives about 1; eroded valleys
are smoother than the peaks above them, so lower is more eroded), and the plain planet's alongside.

Usage: .venv/bin/python benchmarks/terrain_stats.py [--rays 3000] [--chunks 160] [--reference]
(the default planet, PlanetSettings(); last line: JSON)
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
if "voxel_planets" not in sys.modules:  # run as a script, or imported before the package was loaded
    sys.path.insert(0, str(ROOT))
    from tools import repo_package

    repo_package.load()
from voxel_planets.core.attributes import surface_height_slope  # noqa: E402
from voxel_planets.core.chunks import CHUNK_CELLS, ChunkKey  # noqa: E402
from voxel_planets.core.settings import PlanetSettings  # noqa: E402
from voxel_planets.gpu.noise_params import noise_params  # noqa: E402
from voxel_planets.gpu.reference_density import density  # noqa: E402

_CORNERS = np.array([[i >> 2 & 1, i >> 1 & 1, i & 1] for i in range(8)], dtype=np.int64)


def directions(count: int, seed: int = 1) -> np.ndarray:
    """`count` random unit vectors, uniform on the sphere (float64 (count, 3))."""
    d = np.random.default_rng(seed).normal(size=(count, 3))
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def trilinear_density(planet: PlanetSettings, points: np.ndarray) -> np.ndarray:
    """The reference density between lattice points (planet-space points (..., 3), Blender units),
    interpolated trilinearly from the 8 lattice points around each, as marching cubes sees it."""
    g = np.asarray(points, dtype=np.float64) / planet.voxel_size
    base = np.floor(g)
    t = g - base
    corners = base.astype(np.int64)[..., None, :] + _CORNERS
    values = density(corners, noise_params(planet)).astype(np.float64)
    w = np.where(_CORNERS == 1, t[..., None, :], 1.0 - t[..., None, :]).prod(axis=-1)
    return (values * w).sum(axis=-1)


def surface_radii(planet: PlanetSettings, dirs: np.ndarray, step: float = 0.5, iterations: int = 12) -> np.ndarray:
    """The outermost surface radius along each direction: marching in from outer_radius in steps of
    `step` voxels to the first point inside, then bisecting between it and the step before."""
    v = planet.voxel_size
    radii = np.arange(planet.outer_radius + v, planet.inner_radius - 2 * v, -step * v)
    values = trilinear_density(planet, dirs[:, None, :] * radii[None, :, None])
    inside = values < 0
    first = np.where(inside.any(axis=1), inside.argmax(axis=1), len(radii) - 1)
    hi, lo = radii[np.maximum(first - 1, 0)], radii[first]  # hi outside, lo inside
    for _ in range(iterations):
        mid = 0.5 * (hi + lo)
        out = trilinear_density(planet, dirs * mid[:, None]) >= 0
        hi, lo = np.where(out, mid, hi), np.where(out, lo, mid)
    return 0.5 * (hi + lo)


def relief_ratio(planet: PlanetSettings, radii: np.ndarray) -> float:
    return float((radii.max() - radii.min()) / planet.radius)


def ocean_fraction(planet: PlanetSettings, radii: np.ndarray, sea_level: float = 2.0) -> float:
    return float((radii < planet.radius + sea_level).mean())


def surface_chunk_keys(planet: PlanetSettings, count: int, seed: int = 2) -> list[ChunkKey]:
    """Level-0 chunks the surface band passes through, along `count` random directions (each
    direction gives the chunks its ray meets between radius and outer_radius)."""
    size = CHUNK_CELLS * planet.voxel_size
    keys: dict[ChunkKey, None] = {}
    for d in directions(count, seed):
        for r in np.linspace(planet.radius, planet.outer_radius, 4):
            x, y, z = (int(c) for c in np.floor(d * r / size))
            keys[(0, x, y, z)] = None
    return list(keys)


def slope_ratio(meshes, planet: PlanetSettings) -> float:
    """Mean slope of the land's lowest height quartile over that of its highest (mesh vertices)."""
    positions = np.concatenate([m.planet_positions() for m in meshes if m.vertex_count])
    normals = np.concatenate([m.normals for m in meshes if m.vertex_count])
    height, slope = surface_height_slope(positions, normals, planet)
    land = height > 0
    h, s = height[land], slope[land]
    low, high = np.quantile(h, [0.25, 0.75])
    return float(s[h <= low].mean() / s[h >= high].mean())


def eroded(planet: PlanetSettings, on: bool = True) -> PlanetSettings:
    return replace(planet, layers=replace(planet.layers, erosion=on))


def erosion_slope_ratios(planet: PlanetSettings, chunks: int = 160, backend=None) -> dict:
    """erosion_slope_ratio with the erosion layer on and off (the planet's other settings as given),
    from the meshes of the same surface chunks. backend: anything with generate(keys, planet)
    (a gpu.gl_backend.GlBackend by default, closed afterwards)."""
    own = backend is None
    if own:
        from voxel_planets.gpu.gl_backend import GlBackend

        backend = GlBackend(density_cache_chunks=0)
    try:
        out = {}
        for name, on in (("erosion_slope_ratio", True), ("plain_slope_ratio", False)):
            settings = eroded(planet, on)
            out[name] = slope_ratio(backend.generate(surface_chunk_keys(settings, chunks), settings), settings)
        return out
    finally:
        if own:
            backend.close()


def terrain_stats(planet: PlanetSettings | None = None, rays: int = 3000, chunks: int = 160,
                  sea_level: float = 2.0, backend=None) -> dict:
    planet = PlanetSettings() if planet is None else planet
    radii = surface_radii(planet, directions(rays))
    return {"relief_ratio": relief_ratio(planet, radii), "ocean_fraction": ocean_fraction(planet, radii, sea_level),
            **erosion_slope_ratios(planet, chunks, backend)}


def main(argv=None, planet: PlanetSettings | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rays", type=int, default=3000)
    parser.add_argument("--chunks", type=int, default=160, help="directions whose surface chunks are meshed")
    parser.add_argument("--sea-level", type=float, default=2.0)
    parser.add_argument("--reference", action="store_true", help="mesh with the numpy reference, not the GPU")
    args = parser.parse_args(argv)
    backend = None
    if args.reference:
        from voxel_planets.gpu.reference import ReferenceBackend

        backend = ReferenceBackend()
    t0 = time.perf_counter()
    result = terrain_stats(planet, args.rays, args.chunks, args.sea_level, backend)
    result["seconds"] = time.perf_counter() - t0
    print(f"relief {result['relief_ratio']:.4f}, ocean {result['ocean_fraction']:.3f}, slope ratio eroded "
          f"{result['erosion_slope_ratio']:.3f} / plain {result['plain_slope_ratio']:.3f} "
          f"({result['seconds']:.1f} s)")
    print(json.dumps(result))
    return result


if __name__ == "__main__":
    main()

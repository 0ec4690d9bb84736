"""Crater statistics: how much of a moon the crater layer dents, and what the density pass pays for it.

coverage: the share of random directions whose outermost surface the craters move by more than 1 unit
(inside a bowl or on a rim), from the reference density along rays (terrain_stats.surface_radii), with
the shares dented deeper than 5 and 20 units and the deepest dent and highest rim alongside.
cost (--cost): the GPU density pass alone (GlBackend.density_grids) over the same surface chunks with
craters on and off, interleaved, best of --repeat.

Usage: .venv/bin/python benchmarks/craters.py [--rays 3000] [--cost] [--chunks 64] [--repeat 5]
(the moon-like test planet with default crater settings, and the suggested Moon preset; last line: JSON)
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
from voxel_planets.core.settings import NoiseSettings, PlanetSettings, TerrainLayers  # noqa: E402

from benchmarks.terrain_stats import directions, surface_chunk_keys, surface_radii  # noqa: E402

# A moon-like base (low, smooth fBm; no continents, ridges or erosion) with the default crater settings.
MOON_TEST = PlanetSettings(radius=1800.0, voxel_size=8.0,
                           noise=NoiseSettings(seed=17, frequency=1 / 600, amplitude=20.0, octaves=5, min_height=0.0),
                           layers=TerrainLayers(continents=False, ridges=False, erosion=False, craters=True))
# The Moon preset (presets/planet/Moon.py): gentle hills under basins up to 490 units across.
MOON = PlanetSettings(radius=1700.0, voxel_size=8.0,
                      noise=NoiseSettings(seed=17, frequency=1 / 500, amplitude=30.0, octaves=6, lacunarity=2.1,
                                          persistence=0.5, min_height=0.0),
                      layers=TerrainLayers(continents=False, ridges=False, erosion=False, craters=True,
                                           crater_frequency=1 / 700, crater_depth=0.3, crater_rim=0.3))


def without_craters(planet: PlanetSettings) -> PlanetSettings:
    return replace(planet, layers=replace(planet.layers, craters=False))


def crater_dents(planet: PlanetSettings, rays: int = 3000, seed: int = 7) -> np.ndarray:
    """How far the craters move the outermost surface along `rays` random directions (units, + up)."""
    dirs = directions(rays, seed)
    return surface_radii(planet, dirs) - surface_radii(without_craters(planet), dirs)


def coverage(planet: PlanetSettings, rays: int = 3000) -> dict:
    dent = crater_dents(planet, rays)
    return {"coverage": float((np.abs(dent) > 1.0).mean()), "deeper_5": float((dent < -5.0).mean()),
            "deeper_20": float((dent < -20.0).mean()), "deepest": float(dent.min()), "highest": float(dent.max()),
            "bound": list(planet.layers.crater_reach)}


def density_cost(planet: PlanetSettings, chunks: int = 64, repeat: int = 5) -> dict:
    """Best time of the density pass over `chunks` surface chunks, craters on and off, interleaved."""
    from voxel_planets.gpu.gl_backend import GlBackend

    keys = surface_chunk_keys(planet, chunks)[:chunks]
    plain = without_craters(planet)
    gl = GlBackend(density_cache_chunks=0)
    try:
        gl.density_grids(keys, plain)
        gl.density_grids(keys, planet)
        best = {"plain_s": float("inf"), "craters_s": float("inf")}
        for _ in range(repeat):
            for name, settings in (("plain_s", plain), ("craters_s", planet)):
                t0 = time.perf_counter()
                gl.density_grids(keys, settings)
                best[name] = min(best[name], time.perf_counter() - t0)
        device = gl.name
    finally:
        gl.close()
    return {"device": device, "chunks": len(keys), **best, "ratio": best["craters_s"] / best["plain_s"]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rays", type=int, default=3000)
    parser.add_argument("--cost", action="store_true", help="also time the GPU density pass")
    parser.add_argument("--chunks", type=int, default=64)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    result = {}
    for name, planet in (("moon_test", MOON_TEST), ("moon_preset", MOON)):
        t0 = time.perf_counter()
        result[name] = coverage(planet, args.rays)
        if args.cost:
            result[name].update(density_cost(planet, args.chunks, args.repeat))
        print(name, result[name], f"({time.perf_counter() - t0:.1f} s)", flush=True)
    print(json.dumps(result))


if __name__ == "__main__":
    main()

"""Benchmark the ring LOD planner: plan and diff times, chunk counts per level.

Run as `.venv/bin/python benchmarks/lod.py`. The last line is one JSON object with the headline numbers.
"""

from __future__ import annotations

import json
import math
import statistics
import sys
import time
from collections import Counter
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from tools import repo_package  # noqa: E402

repo_package.load()

from voxel_planets.core.chunks import CHUNK_CELLS  # noqa: E402
from voxel_planets.core.settings import LodSettings, NoiseSettings, PlanetSettings, TerrainLayers  # noqa: E402
from voxel_planets.lod import Planner, diff, droppable, plan  # noqa: E402

# Plain fBm, as the tables in docs/performance.md were measured (the default planet has more layers on).
PLAIN_LAYERS = TerrainLayers(continents=False, ridges=False, erosion=False)

RUNS = 31
DIRECTION = (0.3, -0.5, 0.8124038404635961)  # a generic unit vector: no axis symmetry to flatter us


def median_ms(fn, runs: int = RUNS) -> float:
    fn()  # warm caches and numpy dispatch
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times) * 1e3


def at_height(planet: PlanetSettings, height: float) -> tuple[float, float, float]:
    r = planet.radius + height
    return tuple(r * d for d in DIRECTION)


def tangent_move(viewer, distance: float) -> tuple[float, float, float]:
    """Move perpendicular to DIRECTION (along the surface) by `distance`."""
    t = (0.8, 0.0, -0.3 * 0.8 / DIRECTION[2])
    n = math.sqrt(sum(v * v for v in t))
    return tuple(v + distance * c / n for v, c in zip(viewer, t))


def scene(name: str, planet: PlanetSettings, lod: LodSettings, viewer) -> dict:
    keys = plan(viewer, planet, lod)
    plan_ms = median_ms(lambda: plan(viewer, planet, lod))
    levels = sorted(Counter(k[0] for k in keys).items())
    # Small camera move: a bit over two level-0 chunks, which always moves the level-0 cube.
    edge = CHUNK_CELLS * planet.voxel_size
    moved = tangent_move(viewer, 2.1 * edge)
    nxt = plan(moved, planet, lod)
    diff_ms = median_ms(lambda: diff(keys, nxt, moved, planet))
    to_build, to_drop = diff(keys, nxt, moved, planet)
    half_ready = set(keys & nxt) | set(to_build[: len(to_build) // 2])
    droppable_ms = median_ms(lambda: droppable(to_drop, half_ready, nxt))
    planner = Planner()
    planner.update(viewer, planet, lod)
    jitter = tangent_move(viewer, 0.1 * edge)
    hold_ms = median_ms(lambda: planner.update(jitter, planet, lod))
    print(
        f"{name}: radius {planet.radius:g}, voxel {planet.voxel_size:g}, "
        f"amplitude {planet.noise.amplitude:g}, viewer |p| - radius = "
        f"{math.sqrt(sum(v * v for v in viewer)) - planet.radius:g}"
    )
    print(f"  plan {plan_ms:.3f} ms, {len(keys)} chunks; per level: " + ", ".join(f"L{lv}:{n}" for lv, n in levels))
    print(
        f"  move {2.1 * edge:g}: diff {diff_ms:.3f} ms (+{len(to_build)} / -{len(to_drop)}), "
        f"droppable {droppable_ms:.3f} ms, Planner.update within hysteresis {hold_ms:.4f} ms"
    )
    return {
        "plan_ms": round(plan_ms, 4),
        "chunks": len(keys),
        "levels": {str(lv): n for lv, n in levels},
        "diff_ms": round(diff_ms, 4),
        "diff_build": len(to_build),
        "diff_drop": len(to_drop),
        "droppable_ms": round(droppable_ms, 4),
        "hold_ms": round(hold_ms, 5),
    }


def main() -> None:
    lod = LodSettings(rings=4, max_levels=24)
    report = PlanetSettings(layers=PLAIN_LAYERS, radius=50_000.0, voxel_size=8.0,
                            noise=NoiseSettings(frequency=1 / 2000, min_height=0.0, amplitude=1000.0))
    earth = PlanetSettings(layers=PLAIN_LAYERS, radius=6_371_000.0, voxel_size=1.0,
                           noise=NoiseSettings(frequency=1 / 2000, min_height=0.0, amplitude=8000.0))
    print(f"lod: rings {lod.rings}, max_levels {lod.max_levels}, hysteresis {lod.hysteresis}")
    r = scene("report planet, camera 5000 above the surface", report, lod, at_height(report, 5000.0))
    e = scene("earth, camera 100 m above the sphere", earth, lod, at_height(earth, 100.0))
    f = scene("report planet from 100 radii", report, lod, at_height(report, 99.0 * report.radius))
    result = {
        "report_plan_ms": r["plan_ms"],
        "earth_plan_ms": e["plan_ms"],
        "far_plan_ms": f["plan_ms"],
        "report_chunks": r["chunks"],
        "earth_chunks": e["chunks"],
        "far_chunks": f["chunks"],
        "report_diff_ms": r["diff_ms"],
        "earth_diff_ms": e["diff_ms"],
        "earth_diff_build": e["diff_build"],
        "earth_diff_drop": e["diff_drop"],
        "earth_droppable_ms": e["droppable_ms"],
        "earth_hold_ms": e["hold_ms"],
        "report_levels": r["levels"],
        "earth_levels": e["levels"],
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()

"""Cracks between LOD levels, before and after Transvoxel transition cells, and what the cells cost.

For seeded viewer positions around two rough planets (one with warped overhangs and caves) it welds
every chunk of the plan into one mesh (bake/weld.py, exact lattice-edge keys) and counts boundary
edges (cracks) and non-manifold edges, with the cells off and on. Timing: the same plans generated
with and without the cells, side by side in one run (best of 3), plus the masks' planning cost.

Usage: .venv/bin/python benchmarks/seams.py [--views 12]   (last line: JSON)
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))
from tools import repo_package  # noqa: E402

repo_package.load()
from helpers import nonmanifold_vertices, topology  # noqa: E402
from voxel_planets.bake import weld_chunks  # noqa: E402
from voxel_planets.core.settings import LodSettings, NoiseSettings, PlanetSettings, TerrainLayers  # noqa: E402
from voxel_planets.gpu.gl_backend import GlBackend  # noqa: E402
from voxel_planets.lod import plan, transition_masks  # noqa: E402

# Plain fBm, as the tables in docs/performance.md were measured (the default planet has more layers on).
PLAIN_LAYERS = TerrainLayers(continents=False, ridges=False, erosion=False)

PLANETS = {
    "rough": PlanetSettings(layers=PLAIN_LAYERS, radius=300.0, voxel_size=4.0,
                            noise=NoiseSettings(seed=7, frequency=1 / 90, amplitude=40.0, octaves=5, min_height=0.2)),
    "caves": PlanetSettings(radius=300.0, voxel_size=4.0,
                            noise=NoiseSettings(seed=3, frequency=1 / 70, amplitude=30.0, octaves=4, min_height=0.2),
                            layers=TerrainLayers(continents=False, ridges=False, erosion=False, warp=True,
                                                 warp_frequency=1 / 150, warp_amplitude=20.0, caves=True,
                                                 cave_frequency=1 / 40, cave_depth_min=6.0)),
}


def best_of(fn, repeat=3):
    best, result = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - t0)
    return best, result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--views", type=int, default=12)
    args = parser.parse_args()
    rng = np.random.default_rng(2026)
    gl = GlBackend(density_cache_chunks=0)  # repeats must pay for density each time, as a new chunk does
    rows = []
    for name, planet in PLANETS.items():
        for _ in range(args.views):
            d = rng.normal(size=3)
            viewer = tuple(d / np.linalg.norm(d) * (planet.radius + rng.uniform(-20, 300)))
            rings = int(rng.integers(1, 4))
            keys = sorted(plan(viewer, planet, LodSettings(rings=rings)))
            mask_s, masks = best_of(lambda keys=keys: transition_masks(keys))
            on = [masks[k] for k in keys]
            row = {"planet": name, "rings": rings, "chunks": len(keys), "levels": len({k[0] for k in keys}),
                   "transition_chunks": sum(1 for m in on if m), "mask_ms": mask_s * 1e3}
            for label, transitions in (("off", None), ("on", on)):
                seconds, meshes = best_of(lambda t=transitions, k=keys, p=planet: gl.generate(k, p, transitions=t))
                welded = weld_chunks(meshes)
                topo = topology(welded.positions, welded.triangles)
                row[f"boundary_edges_{label}"] = topo["boundary_edges"]
                row[f"nonmanifold_edges_{label}"] = topo["nonmanifold_edges"]
                row[f"triangles_{label}"] = welded.triangle_count
                row[f"generate_ms_{label}"] = seconds * 1e3
            row["nonmanifold_vertices_on"] = nonmanifold_vertices(welded.triangles)
            rows.append(row)
            print(f"{name:6} rings {rings} {len(keys):4} chunks {row['levels']} levels: boundary edges "
                  f"{row['boundary_edges_off']:5} -> {row['boundary_edges_on']}, triangles "
                  f"{row['triangles_off']:6} -> {row['triangles_on']:6}, generate {row['generate_ms_off']:6.1f} -> "
                  f"{row['generate_ms_on']:6.1f} ms, masks {row['mask_ms']:.2f} ms")
    gl.close()
    total = {k: sum(r[k] for r in rows) for k in ("boundary_edges_off", "boundary_edges_on", "nonmanifold_edges_on",
                                                   "nonmanifold_vertices_on", "triangles_off", "triangles_on",
                                                   "generate_ms_off", "generate_ms_on")}
    summary = {
        "views": len(rows),
        **total,
        "extra_triangles": total["triangles_on"] / total["triangles_off"] - 1,
        "generate_ratio_on_off": total["generate_ms_on"] / total["generate_ms_off"],
        "max_mask_ms": max(r["mask_ms"] for r in rows),
        "rows": rows,
    }
    print(json.dumps(summary))


if __name__ == "__main__":
    main()

"""Terrain layer cost: chunk throughput with every layer on against plain fBm at the same octaves,
measured side by side (interleaved, best of several) in one run.

Usage: .venv/bin/python benchmarks/terrain.py [--chunks 256]   (last line: JSON)
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))
from tools import repo_package  # noqa: E402

repo_package.load()
from chunks import report_planet, surface_chunks  # noqa: E402
from voxel_planets.core.settings import TerrainLayers  # noqa: E402
from voxel_planets.gpu.gl_backend import GlBackend  # noqa: E402

ALL_LAYERS = TerrainLayers(continents=True, continent_frequency=1 / 40000, ocean_depth=600.0, ridges=True,
                           ridge_height=800.0, warp=True, warp_frequency=1 / 3000, warp_amplitude=500.0,
                           terraces=True, terrace_step=150.0, caves=True, cave_frequency=1 / 600,
                           cave_depth_min=60.0, cave_depth_max=1200.0, erosion=False)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--chunks", type=int, default=256)
    parser.add_argument("--octaves", type=int, default=6)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    plain = report_planet(args.octaves)
    layered = replace(plain, layers=ALL_LAYERS)
    keys = surface_chunks(plain, args.chunks)
    gl = GlBackend(density_cache_chunks=0)  # repeats must pay for density each time, as a new chunk does
    try:
        gl.generate(keys[:64], plain)
        gl.generate(keys[:64], layered)
        best = {"plain": float("inf"), "layers": float("inf")}
        tris = {}
        for _ in range(args.repeat):
            for name, planet in (("plain", plain), ("layers", layered)):
                t0 = time.perf_counter()
                meshes = gl.generate(keys, planet, batch_chunks=128)
                best[name] = min(best[name], time.perf_counter() - t0)
                tris[name] = sum(m.triangle_count for m in meshes)
        device = gl.name
    finally:
        gl.close()
    result = {
        "device": device,
        "chunks": len(keys),
        "octaves": args.octaves,
        "plain_s": best["plain"],
        "all_layers_s": best["layers"],
        "plain_chunks_per_s": len(keys) / best["plain"],
        "all_layers_chunks_per_s": len(keys) / best["layers"],
        "plain_triangles": int(tris["plain"]),
        "all_layers_triangles": int(tris["layers"]),
        "ratio_all_layers": best["layers"] / best["plain"],
    }
    print(f"{len(keys)} chunks, {args.octaves} octaves on {device}: plain {best['plain'] * 1e3:.0f} ms, "
          f"all layers {best['layers'] * 1e3:.0f} ms (ratio {result['ratio_all_layers']:.2f})")
    print(json.dumps(result))


if __name__ == "__main__":
    main()

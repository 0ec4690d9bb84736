"""Triangle shape with and without the sliver-free mesher (PlanetSettings.well_shaped_triangles), on
plans with transition cells, side by side in one run.

Plans: a rings-4 plan of a radius-3,000 planet at voxel 4 (the default terrain, viewer 60 units up)
and seeded views of the two rough planets of benchmarks/seams.py (warp and caves on in the second).
For each plan and setting: the share of triangles whose smallest angle is under 1, 5 and 10 degrees;
the welded plan's boundary and non-manifold edges (bake/weld.py); the surface area against
scikit-image's marching cubes on the same density grids; how far the regular vertices moved between
the two settings (in cells); and the generation time (best of 3, no density cache), on against off.

Usage: .venv/bin/python benchmarks/triangles.py [--views 3]   (last line: JSON)
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))
from tools import repo_package  # noqa: E402

repo_package.load()
from helpers import CAVES, NOISY, area_volume, min_angles, nonmanifold_vertices, topology  # noqa: E402
from seams import best_of  # noqa: E402
from skimage.measure import marching_cubes, mesh_surface_area  # noqa: E402
from voxel_planets.bake import weld_chunks  # noqa: E402
from voxel_planets.core.chunks import chunk_step  # noqa: E402
from voxel_planets.core.settings import LodSettings, PlanetSettings  # noqa: E402
from voxel_planets.gpu.gl_backend import GlBackend  # noqa: E402
from voxel_planets.gpu.reference import density_grid  # noqa: E402
from voxel_planets.gpu.reference_mc import chunk_mesh_arrays  # noqa: E402
from voxel_planets.lod import plan, transition_masks  # noqa: E402

DEFAULT_TERRAIN = PlanetSettings(radius=3000.0, voxel_size=4.0)


def plans(views: int):
    yield "default terrain", DEFAULT_TERRAIN, (0.0, 0.0, DEFAULT_TERRAIN.radius + 60.0), 4
    rng = np.random.default_rng(24)
    for name, planet in (("rough", NOISY), ("caves", CAVES)):
        for _ in range(views):
            d = rng.normal(size=3)
            yield name, planet, tuple(d / np.linalg.norm(d) * (planet.radius + rng.uniform(-20, 200))), 3


def skimage_areas(keys, planet) -> dict:
    """{key: area} of scikit-image's marching cubes over each chunk's own 17**3 samples (no apron), in
    Blender units**2, for the chunks where it makes as many triangles as our plain marching cubes. Where
    it does not, the two resolve ambiguous cells differently (aliased caves at coarse levels): other
    surfaces by design, whatever the clean-up does."""
    areas = {}
    for key in keys:
        grid = density_grid(key, planet)
        d = grid[1:-1, 1:-1, 1:-1]
        if d.min() < 0 < d.max():
            verts, faces, _, _ = marching_cubes(d, level=0.0, method="lorensen")
            plain = chunk_mesh_arrays(grid, 1.0, well_shaped=False)[2]
            if len(plain) == len(faces):
                areas[key] = mesh_surface_area(verts, faces) * (planet.voxel_size * chunk_step(key)) ** 2
    return areas


def chunk_area(meshes, areas) -> float:
    return sum(area_volume(m.positions.astype(np.float64), m.triangles)[0] for m in meshes if m.key in areas)


def measure(gl, planet, keys, masks):
    seconds, meshes = best_of(lambda: gl.generate(keys, planet, transitions=masks))
    angles = np.concatenate([min_angles(m.positions / (planet.voxel_size * chunk_step(m.key)), m.triangles)
                             for m in meshes if m.triangle_count])
    welded = weld_chunks(meshes)
    topo = topology(welded.positions, welded.triangles)
    return meshes, {
        "triangles": len(angles),
        **{f"share_min_angle_lt_{a}": float((angles < a).mean()) for a in (1, 5, 10)},
        "smallest_angle": float(angles.min()),
        "boundary_edges": topo["boundary_edges"],
        "nonmanifold_edges": topo["nonmanifold_edges"],
        "nonmanifold_vertices": nonmanifold_vertices(welded.triangles),
        "generate_ms": seconds * 1e3,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--views", type=int, default=3)
    args = parser.parse_args()
    gl = GlBackend(density_cache_chunks=0)  # each repeat pays for density, as a new chunk does
    rows = []
    for name, shaped, viewer, rings in plans(args.views):
        plain = replace(shaped, well_shaped_triangles=False)
        keys = sorted(plan(viewer, shaped, LodSettings(rings=rings)))
        all_masks = transition_masks(keys)
        masks = [all_masks[k] for k in keys]
        on_meshes, on = measure(gl, shaped, keys, masks)
        off_meshes, off = measure(gl, plain, keys, masks)
        areas = skimage_areas(keys, shaped)
        reference = sum(areas.values())
        area_on, area_off = chunk_area(on_meshes, areas), chunk_area(off_meshes, areas)
        # How far the clamp moved the vertices (chunks without transition faces, where nothing else
        # moves them), and how far any regular vertex moved (secondary positions included), in cells.
        moves = [(np.linalg.norm(a.positions - b.positions, axis=1).max() / (shaped.voxel_size * chunk_step(a.key)),
                  mask) for a, b, mask in zip(on_meshes, off_meshes, masks) if a.vertex_count]
        moved = max((m for m, mask in moves if not mask), default=0.0)
        moved_any = max((m for m, _ in moves), default=0.0)
        row = {"planet": name, "chunks": len(keys), "levels": len({k[0] for k in keys}),
               "transition_chunks": sum(1 for m in masks if m), "on": on, "off": off,
               "area_chunks": len(areas), "skimage_area": reference,
               "area_vs_skimage_on": abs(area_on / reference - 1),
               "area_vs_skimage_off": abs(area_off / reference - 1),
               "max_vertex_move_cells": float(moved), "max_secondary_move_cells": float(moved_any),
               "cost_ratio": on["generate_ms"] / off["generate_ms"]}
        rows.append(row)
        print(f"{name:15} {len(keys):4} chunks, {on['triangles']:6} triangles: under 5 deg"
              f" {off['share_min_angle_lt_5']:.4f} -> {on['share_min_angle_lt_5']:.5f}, under 1 deg"
              f" {off['share_min_angle_lt_1']:.4f} -> {on['share_min_angle_lt_1']:.6f},"
              f" boundary edges {on['boundary_edges']}, area vs skimage {row['area_vs_skimage_off']:.4f} ->"
              f" {row['area_vs_skimage_on']:.4f}, moved {moved:.3f} cells, generate {off['generate_ms']:.0f}"
              f" -> {on['generate_ms']:.0f} ms")
    gl.close()

    def share(key, setting):
        return sum(r[setting][key] * r[setting]["triangles"] for r in rows) / sum(r[setting]["triangles"] for r in rows)

    summary = {
        "plans": len(rows),
        "triangles": sum(r["on"]["triangles"] for r in rows),
        "share_min_angle_lt_5": share("share_min_angle_lt_5", "on"),
        "share_min_angle_lt_1": share("share_min_angle_lt_1", "on"),
        "share_min_angle_lt_10": share("share_min_angle_lt_10", "on"),
        "share_min_angle_lt_5_off": share("share_min_angle_lt_5", "off"),
        "share_min_angle_lt_1_off": share("share_min_angle_lt_1", "off"),
        "smallest_angle": min(r["on"]["smallest_angle"] for r in rows),
        "boundary_edges": sum(r["on"]["boundary_edges"] for r in rows),
        "nonmanifold_edges": sum(r["on"]["nonmanifold_edges"] for r in rows),
        "nonmanifold_vertices": sum(r["on"]["nonmanifold_vertices"] for r in rows),
        "area_vs_skimage": max(r["area_vs_skimage_on"] for r in rows),
        "area_vs_skimage_off": max(r["area_vs_skimage_off"] for r in rows),
        "max_vertex_move_cells": max(r["max_vertex_move_cells"] for r in rows),
        "max_secondary_move_cells": max(r["max_secondary_move_cells"] for r in rows),
        "generator_cost_ratio": sum(r["on"]["generate_ms"] for r in rows) / sum(r["off"]["generate_ms"] for r in rows),
        "rows": rows,
    }
    print(json.dumps(summary))


if __name__ == "__main__":
    main()

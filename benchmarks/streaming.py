"""Streaming cost in a full scene: write a batch of 200 chunks into a scene that already holds the
meshes of 4,000 chunks, against a raw attribute-API fill of the same chunks into one fresh mesh (merged
arrays, the same normals, height and slope), side by side in one run. Then the batch's region meshes
filled as live mode fills them, their pieces carrying edges, against the same pieces without (Blender
derives the edges), and what making the pieces with edges costs the thread that makes them.

Usage: .venv/bin/python benchmarks/streaming.py   (last line: JSON)
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from tools import blender_session  # noqa: E402

BACKGROUND_CHUNKS = 4000
BATCH_CHUNKS = 200


def main() -> None:
    ext, _ = blender_session.start(ROOT / "out" / "bench-user")
    import bpy

    mod = {name: sys.modules[f"{ext.__name__}.{name}"] for name in (
        "core.regions", "core.chunks", "core.attributes", "schedule.stream", "scene.scene_writer",
        "scene.mesh_writer", "gpu.api")}
    bpy.ops.wm.read_homefile(use_empty=True)
    bpy.ops.planet.add(radius=2000.0, generate=False)
    obj = bpy.context.active_object
    obj.planet.voxel_size = 4.0
    planet, _ = obj.planet.to_settings()

    background, batch = background_and_batch(mod, planet)
    t0 = time.perf_counter()
    meshes = mod["gpu.api"].generate_chunks(background + batch, planet)
    generate_s = time.perf_counter() - t0
    bg_meshes, batch_meshes = meshes[: len(background)], meshes[len(background) :]

    stream = mod["schedule.stream"].stream_for(obj.planet.uid)
    stream.settings = planet
    stream.plan = frozenset(background + batch)
    stream.pending = set(stream.plan)
    mod["scene.scene_writer"].write_regions(obj, stream, stream.arrive(bg_meshes))
    objects_before = len(bpy.data.objects)
    stream_s = timed_write(mod, obj, stream, batch_meshes, "--profile" in sys.argv)
    raw_fill_s = raw_fill(bpy, mod, batch_meshes, planet)

    edges = region_fills(bpy, mod, batch_meshes, planet)

    triangles = int(sum(m.triangle_count for m in batch_meshes))
    result = {
        "stream_s": stream_s,
        "raw_fill_s": raw_fill_s,
        "ratio": stream_s / raw_fill_s,
        "objects_in_scene": len(bpy.data.objects),
        "objects_before_batch": objects_before,
        "chunks_in_scene": len(stream.chunks),
        "batch_chunks": len(batch_meshes),
        "batch_triangles": triangles,
        "generate_s": generate_s,
        **edges,
        "backend": mod["gpu.api"].backend_status(),
    }
    print(f"200 chunks ({triangles:,} triangles) into a scene of {objects_before} objects holding "
          f"{len(background)} chunks: {stream_s * 1e3:.1f} ms vs raw fill {raw_fill_s * 1e3:.1f} ms "
          f"(ratio {result['ratio']:.2f})")
    print(f"their {edges['regions']} regions filled with the pieces' edges {edges['fill_with_edges_s'] * 1e3:.1f} ms "
          f"vs Blender's edge pass {edges['fill_s'] * 1e3:.1f} ms; pieces with edges "
          f"{edges['pieces_with_edges_s'] * 1e3:.1f} ms vs without {edges['pieces_s'] * 1e3:.1f} ms")
    print(json.dumps(result))


def background_and_batch(mod, planet):
    """Level-0 chunks that meet the surface band, region by region: BACKGROUND_CHUNKS to fill the scene
    first, then a batch of BATCH_CHUNKS in regions of its own."""
    import numpy as np

    size = mod["core.chunks"].CHUNK_CELLS * planet.voxel_size
    n = int(planet.outer_radius // size) + 1
    lo = np.stack(np.meshgrid(*[np.arange(-n, n)] * 3, indexing="ij"), -1).reshape(-1, 3)
    near = np.linalg.norm(np.clip(0, lo * size, (lo + 1) * size), axis=1)
    far = np.linalg.norm(np.maximum(np.abs(lo * size), np.abs((lo + 1) * size)), axis=1)
    band = lo[(near <= planet.outer_radius) & (far >= planet.inner_radius)]
    keys = [(0, *map(int, k)) for k in band]
    by_region = mod["core.regions"].group_by_region(keys)
    background, batch = [], []
    for region in sorted(by_region):
        target = background if len(background) < BACKGROUND_CHUNKS else batch
        if target is batch and len(batch) >= BATCH_CHUNKS:
            break
        target.extend(by_region[region])
    return background[:BACKGROUND_CHUNKS], batch[:BATCH_CHUNKS]


def timed_write(mod, obj, stream, meshes, profile: bool) -> float:
    """Seconds to stream the meshes into the planet's region objects (with --profile, the top of a
    cProfile of it too)."""
    import cProfile
    import pstats

    profiler = cProfile.Profile() if profile else None
    t0 = time.perf_counter()
    if profiler:
        profiler.enable()
    mod["scene.scene_writer"].write_regions(obj, stream, stream.arrive(meshes))
    seconds = time.perf_counter() - t0
    if profiler:
        profiler.disable()
        pstats.Stats(profiler).sort_stats("tottime").print_stats(12)
    return seconds


def region_fills(bpy, mod, meshes, planet, rounds: int = 5) -> dict:
    """Best of `rounds`: the meshes' pieces made without and with edges (the job's prepare in live mode),
    and their regions merged and filled into fresh meshes from each."""
    regions = mod["core.regions"]
    writer = mod["scene.mesh_writer"]
    best = {"pieces_s": float("inf"), "pieces_with_edges_s": float("inf"), "fill_s": float("inf"),
            "fill_with_edges_s": float("inf")}
    groups = regions.group_by_region([m.key for m in meshes])
    for _ in range(rounds):
        for label, make in (("pieces_s", regions.pieces_with_triangles),
                            ("pieces_with_edges_s", regions.pieces_with_edges)):
            t0 = time.perf_counter()
            pieces = {p.source.key: p for p in make(meshes, planet)}
            best[label] = min(best[label], time.perf_counter() - t0)
            fill = "fill_with_edges_s" if label == "pieces_with_edges_s" else "fill_s"
            targets = [bpy.data.meshes.new("region fill") for _ in groups]
            t0 = time.perf_counter()
            for target, keys in zip(targets, groups.values()):
                writer.fill_region_mesh(target, regions.merge_pieces([pieces[k] for k in keys if k in pieces]))
            best[fill] = min(best[fill], time.perf_counter() - t0)
            bpy.data.batch_remove(targets)
    return {**best, "regions": len(groups), "fill_edges_ratio": best["fill_s"] / best["fill_with_edges_s"]}


def raw_fill(bpy, mod, meshes, planet) -> float:
    """The baseline: the same chunks written the plainest way, into one fresh mesh (merged arrays, the
    same attributes, the attribute API). What it leaves out is exactly what streaming adds: region
    bookkeeping and objects in a scene that is already full."""
    import numpy as np

    raw = bpy.data.meshes.new("raw fill")
    t0 = time.perf_counter()
    pos, nrm, tri = mod["core.regions"].merge_meshes(meshes, np.zeros(3))
    height, slope = mod["core.attributes"].surface_height_slope(pos.astype(np.float64), nrm, planet)
    mod["scene.mesh_writer"].fill_mesh(raw, pos, nrm, tri, {"height": height, "slope": slope})
    return time.perf_counter() - t0


if __name__ == "__main__":
    main()

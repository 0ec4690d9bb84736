"""Streaming cost in a full scene: write a batch of 200 chunks into a scene that already holds the
meshes of 4,000 chunks, against a raw attribute-API fill of the same chunks into one fresh mesh (merged
arrays, the same normals, height and slope), side by side in one run.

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
    import numpy as np

    regions = sys.modules[f"{ext.__name__}.core.regions"]
    keys_mod = sys.modules[f"{ext.__name__}.core.chunks"]
    stream_mod = sys.modules[f"{ext.__name__}.schedule.stream"]
    writer = sys.modules[f"{ext.__name__}.scene.scene_writer"]
    mesh_writer = sys.modules[f"{ext.__name__}.scene.mesh_writer"]
    api = sys.modules[f"{ext.__name__}.gpu.api"]

    bpy.ops.wm.read_homefile(use_empty=True)
    bpy.ops.planet.add(radius=2000.0, generate=False)
    obj = bpy.context.active_object
    obj.planet.voxel_size = 4.0
    planet, _ = obj.planet.to_settings()

    # Surface chunks of level 0, grouped by region so the batch lands in regions of its own.
    size = 16 * planet.voxel_size
    n = int(planet.outer_radius // size) + 1
    lo = np.stack(np.meshgrid(*[np.arange(-n, n)] * 3, indexing="ij"), -1).reshape(-1, 3)
    near = np.linalg.norm(np.clip(0, lo * size, (lo + 1) * size), axis=1)
    far = np.linalg.norm(np.maximum(np.abs(lo * size), np.abs((lo + 1) * size)), axis=1)
    band = lo[(near <= planet.outer_radius) & (far >= planet.inner_radius)]
    keys = [keys_mod.ChunkKey(0, *map(int, k)) for k in band]
    by_region = regions.group_by_region(keys)
    background, batch = [], []
    for region in sorted(by_region):
        target = background if len(background) < BACKGROUND_CHUNKS else batch
        if target is batch and len(batch) >= BATCH_CHUNKS:
            break
        target.extend(by_region[region])
    background, batch = background[:BACKGROUND_CHUNKS], batch[:BATCH_CHUNKS]
    t0 = time.perf_counter()
    meshes = api.generate_chunks(background + batch, planet)
    generate_s = time.perf_counter() - t0
    bg_meshes, batch_meshes = meshes[: len(background)], meshes[len(background) :]

    stream = stream_mod.stream_for(obj.planet.uid)
    stream.settings = planet
    stream.plan = frozenset(background + batch)
    stream.pending = set(stream.plan)
    writer.write_regions(obj, stream, stream.arrive(bg_meshes))
    objects_before = len(bpy.data.objects)

    import cProfile
    import pstats

    profile = cProfile.Profile() if "--profile" in sys.argv else None
    t0 = time.perf_counter()
    if profile:
        profile.enable()
    writer.write_regions(obj, stream, stream.arrive(batch_meshes))
    stream_s = time.perf_counter() - t0
    if profile:
        profile.disable()
        pstats.Stats(profile).sort_stats("tottime").print_stats(12)

    # The raw baseline: the same chunks written the plainest way, into one fresh mesh: merge their
    # arrays, compute the same attributes, fill through the attribute API. What it leaves out is
    # exactly what streaming adds: region bookkeeping and objects in a scene that is already full.
    attributes = sys.modules[f"{ext.__name__}.core.attributes"]
    raw = bpy.data.meshes.new("raw fill")
    t0 = time.perf_counter()
    pos, nrm, tri = regions.merge_meshes(batch_meshes, np.zeros(3))
    height, slope = attributes.surface_height_slope(pos.astype(np.float64), nrm, planet)
    floats = {"height": height, "slope": slope}
    mesh_writer.fill_mesh(raw, pos, nrm, tri, floats)
    raw_fill_s = time.perf_counter() - t0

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
        "backend": api.backend_status(),
    }
    print(f"200 chunks ({triangles:,} triangles) into a scene of {objects_before} objects holding "
          f"{len(background)} chunks: {stream_s * 1e3:.1f} ms vs raw fill {raw_fill_s * 1e3:.1f} ms "
          f"(ratio {result['ratio']:.2f})")
    print(json.dumps(result))


if __name__ == "__main__":
    main()

"""The disk chunk cache and a render farm: reading a cached chunk against generating it, a frame's
LOD build with a warm cache against a cold one (the ground frame and the orbit frame of a default
planet's fly-in), and Flamenco (a Manager and one, then two, Workers on loopback) rendering the farm
tests' 12-frame fly-in on a cold cache: frames per minute, the second Worker's cache hit rate, and
whether every frame equals a single-process render without a cache.

Usage: .venv-5.3/bin/python benchmarks/farm.py [--no-farm] [--repeat 3]
Last line: JSON with cache_read_vs_generate, cache_hit_frame_build_ratio_ground and _orbit,
farm_frames_identical, farm_hit_rate, farm_two_workers_vs_one (and the frames per minute behind it).
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from tools import blender_session, farm_scene, flamenco  # noqa: E402


def mod(ext, name):
    return importlib.import_module(f"{ext.__name__}.{name}")


def read_vs_generate(ext, repeat: int) -> dict:
    """Seconds to read 256 ground-level chunks (with their transition masks) from the cache, against
    generating them on the GPU with no density left on it from before, best of `repeat`, in batches."""
    settings, lod, chunk_cache = mod(ext, "core.settings"), mod(ext, "lod"), mod(ext, "gpu.chunk_cache")
    gl_backend = mod(ext, "gpu.gl_backend")
    planet = settings.PlanetSettings()
    viewer = (0.0, 0.0, planet.radius + planet.land_bound)
    plan = lod.plan(viewer, planet, settings.LodSettings())
    masks = lod.transition_masks(plan)
    keys = lod.nearest_first(plan, viewer, planet)[:256]
    backend = gl_backend.GlBackend(density_cache_chunks=0)
    folder = Path(tempfile.mkdtemp(prefix="voxel-planets-cache-bench-"))
    try:
        backend.generate(keys[:64], planet, transitions=[masks[k] for k in keys[:64]])  # compile, allocate
        generate = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            meshes = backend.generate(keys, planet, batch_chunks=64, transitions=[masks[k] for k in keys])
            generate.append(time.perf_counter() - t0)
        cache = chunk_cache.ChunkCache(folder)
        cache.write(planet, meshes, "exact")
        read = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            back = cache.read(planet, keys, [masks[k] for k in keys], "exact")
            read.append(time.perf_counter() - t0)
        assert all(b is not None and b.triangles.tobytes() == m.triangles.tobytes() for b, m in zip(back, meshes))
        size = cache.size_bytes()
    finally:
        backend.close()
        shutil.rmtree(folder, ignore_errors=True)
    return {"chunks": len(keys), "generate_s": min(generate), "read_s": min(read), "cache_bytes": size,
            "ratio": min(read) / min(generate)}


def frame_builds(ext, bpy, repeat: int) -> dict:
    """A render frame's LOD build (refresh at render detail, from the camera alone) of the default
    planet, cold (empty cache, a fresh generator) against warm (the cache full, a fresh generator and
    stream, as a farm Worker starting on the frame), at the fly-in's first (orbit) and last (2 m above
    the ground) frames."""
    api, refresh = mod(ext, "gpu.api"), mod(ext, "scene.refresh")
    bpy.ops.wm.read_homefile(use_factory_startup=True)
    scene = bpy.context.scene
    assert bpy.ops.planet.add(generate=False) == {"FINISHED"}
    obj = bpy.context.active_object
    scene.cursor.location = (0.0, 0.0, obj.planet.radius)
    scene.frame_start, scene.frame_end = 1, 48
    assert bpy.ops.planet.fly_in_camera(new_camera=True, end_height=2.0) == {"FINISHED"}
    cache = api.shared_cache()
    out = {}
    for name, frame in (("orbit", 1), ("ground", 48)):
        with mod(ext, "scene.handlers").suspended():  # the camera only: the frame is built below
            scene.frame_set(frame)
        times = {"cold": [], "warm": []}
        for _ in range(repeat):
            for state in ("cold", "warm"):
                if state == "cold":
                    cache.clear()
                api.stop_shared_workers()
                api.shared_worker()  # started before the clock: a Worker's generator is up already
                bpy.context.view_layer.objects.active = obj
                bpy.ops.planet.clear()  # the stream and its meshes in memory go
                report = refresh.refresh_planet(obj, scene, deterministic=True, render=True)
                times[state].append(report.seconds)
        out[name] = {"cold_s": min(times["cold"]), "warm_s": min(times["warm"]), "chunks": report.chunks,
                     "ratio": min(times["warm"]) / min(times["cold"])}
    return out


def farm_run(bpy, ext, binaries, root: Path, workers: int, reference: dict, linux: Path) -> dict:
    """The stock job type, a frame a task, on a cold cache, with `workers` Workers."""
    blend = root / "shared" / "planet.blend"
    shutil.rmtree(blend.parent / "planet_cache", ignore_errors=True)
    env = {"VOXEL_PLANETS_STANDIN_ZIP": str(linux)}
    with flamenco.Farm(root / f"farm-{workers}", binaries, flamenco.standin_command(), env) as farm:
        farm.start_manager()
        names = [f"worker-{i}" for i in range(workers)]
        for name in names:
            farm.start_worker(name)
        farm.wait_for_workers(workers)
        out = root / f"out-{workers}"
        t0 = time.perf_counter()
        job = farm.submit("simple-blender-render", f"fly-in, {workers} workers",
                          farm_scene.render_settings(blend, out, 1))
        farm.wait_for_job(job, poll_s=0.2)
        seconds = time.perf_counter() - t0
        counts = farm_scene.cache_counts(farm, job)
        started: dict[str, int] = {}  # each Worker's first task: the later one started second
        for task in farm.tasks(job):
            started.setdefault((task.get("worker") or {}).get("name", "?"), task.get("index_in_job", 0))
    identical = all(np.array_equal(farm_scene.frame_pixels(bpy, out / f"{f:06d}.png"), want)
                    for f, want in reference.items())
    rates = {w: r / max(r + m, 1) for w, (r, m) in counts.items()}
    second = max(started, key=started.get) if len(started) > 1 else next(iter(started))
    return {"workers": workers, "seconds": seconds, "frames_per_minute": 60 * len(reference) / seconds,
            "identical": identical, "hit_rates": rates, "second_worker_hit_rate": rates[second]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--no-farm", dest="farm", action="store_false", help="the cache figures alone")
    args = parser.parse_args()
    ext, linux = blender_session.start(ROOT / "out" / "farm-user", disk_cache=True)
    import bpy

    prefs = bpy.context.preferences.addons[ext.__name__].preferences
    prefs.cache_folder = str(ROOT / "out" / "farm-cache")
    result = {"cores": os.cpu_count()}
    rg = read_vs_generate(ext, args.repeat)
    print(f"256 chunks: generate {rg['generate_s']:.3f} s, read {rg['read_s']:.4f} s from the cache "
          f"({rg['cache_bytes'] / 2**20:.1f} MB): {rg['ratio']:.3f}", flush=True)
    builds = frame_builds(ext, bpy, args.repeat)
    for name, row in builds.items():
        print(f"{name} frame, {row['chunks']} chunks: cold {row['cold_s']:.2f} s, warm {row['warm_s']:.2f} s: "
              f"{row['ratio']:.3f}", flush=True)
    result.update(cache_read_vs_generate=rg["ratio"], read_vs_generate=rg,
                  cache_hit_frame_build_ratio_ground=builds["ground"]["ratio"],
                  cache_hit_frame_build_ratio_orbit=builds["orbit"]["ratio"], frame_builds=builds)
    if args.farm:
        binaries = flamenco.build()
        root = Path(tempfile.mkdtemp(prefix="voxel-planets-farm-bench-"))
        try:
            blend = root / "shared" / "planet.blend"
            blend.parent.mkdir(parents=True)
            farm_scene.save_fly_in(bpy, blend)
            prefs.use_disk_cache = False  # the reference renders without any cache
            bpy.context.scene.render.filepath = str(root / "reference" / "######")
            bpy.ops.render.render(animation=True)
            reference = {f: farm_scene.frame_pixels(bpy, root / "reference" / f"{f:06d}.png")
                         for f in range(1, farm_scene.FRAMES + 1)}
            runs = [farm_run(bpy, ext, binaries, root, n, reference, linux) for n in (1, 2)]
        finally:
            shutil.rmtree(root, ignore_errors=True)
        for run in runs:
            print(f"{run['workers']} worker(s): {run['frames_per_minute']:.1f} frames/min, hit rates "
                  f"{run['hit_rates']}, identical {run['identical']}", flush=True)
        result.update(farm_frames_identical=all(r["identical"] for r in runs),
                      farm_hit_rate=runs[1]["second_worker_hit_rate"],
                      farm_two_workers_vs_one=runs[1]["frames_per_minute"] / runs[0]["frames_per_minute"],
                      farm_runs=runs)
    result["device"] = mod(ext, "gpu.api").backend_status()
    print(json.dumps(result))


if __name__ == "__main__":
    main()

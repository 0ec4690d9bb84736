"""Chunk generation throughput: GPU batched (OpenGL, and WebGPU through wgpu) vs one chunk per dispatch
vs the numpy reference (on one thread and on every core), the marching-cubes stage alone against
scikit-image, and the density pass with and without skipping the noise far from the surface shell (on
the orbit test's LOD plan), side by side in one run.

Usage: .venv/bin/python benchmarks/chunks.py [--chunks 512]   (last line: JSON)
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from tools import repo_package  # noqa: E402

repo_package.load()
from voxel_planets.core.chunks import ChunkKey  # noqa: E402
from voxel_planets.core.settings import LodSettings, NoiseSettings, PlanetSettings, TerrainLayers  # noqa: E402
from voxel_planets.gpu.gl_backend import GlBackend  # noqa: E402
from voxel_planets.gpu.noise_params import SHELL_SKIP_STEPS  # noqa: E402
from voxel_planets.gpu.reference import ReferenceBackend  # noqa: E402
from voxel_planets.gpu.wgpu_backend import WgpuBackend  # noqa: E402
from voxel_planets.lod import plan  # noqa: E402

# Plain fBm, as the tables in docs/performance.md were measured (the default planet has more layers on).
PLAIN_LAYERS = TerrainLayers(continents=False, ridges=False, erosion=False)


def report_planet(octaves: int) -> PlanetSettings:
    """The orbit test's planet: radius 50,000, 8-unit voxels, a fixed seed."""
    return PlanetSettings(layers=PLAIN_LAYERS, radius=50_000.0, voxel_size=8.0,
                          noise=NoiseSettings(seed=1234, frequency=1 / 4000, amplitude=1500.0, octaves=octaves,
                                              min_height=0.2))


def surface_chunks(planet: PlanetSettings, count: int) -> list[ChunkKey]:
    """`count` level-0 chunks that the surface passes through, in a patch around the north pole."""
    size = 16 * planet.voxel_size
    keys, ring = [], 0
    while len(keys) < count:
        for x in range(-ring, ring + 1):
            for y in range(-ring, ring + 1):
                if max(abs(x), abs(y)) != ring:
                    continue
                z = np.sqrt(max(planet.radius**2 - ((x + 0.5) * size) ** 2 - ((y + 0.5) * size) ** 2, 0))
                keys.append((0, x, y, int((z + planet.noise.amplitude * 0.3) // size)))
        ring += 1
    return keys[:count]


def timed(fn, repeat=3):
    best = float("inf")
    result = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - t0)
    return best, result


def measure(gl: GlBackend, webgpu: WgpuBackend, float_float: WgpuBackend, octaves: int, count: int, batch: int,
            sample: int) -> dict:
    planet = report_planet(octaves)
    keys = surface_chunks(planet, count)
    for backend in (gl, webgpu, float_float):
        backend.generate(keys[:batch], planet, batch)  # warm up: first dispatch compiles and allocates

    readback = [0.0]

    def batched(backend):
        readback[0] = 0.0
        out = []
        for start in range(0, len(keys), batch):
            out += backend.generate_batch(keys[start : start + batch], planet)
            readback[0] += backend.last.readback_s
        return out

    # OpenGL, wgpu and wgpu without doubles (as on Metal) in turn, best of 3 each, under the same load.
    batch_s = wgpu_s = float_float_s = float("inf")
    for _ in range(3):
        seconds, meshes = timed(lambda: batched(gl), repeat=1)
        if seconds < batch_s:
            batch_s, readback_s = seconds, readback[0]
        seconds, wgpu_meshes = timed(lambda: batched(webgpu), repeat=1)
        wgpu_s = min(wgpu_s, seconds)
        seconds, float_float_meshes = timed(lambda: batched(float_float), repeat=1)
        float_float_s = min(float_float_s, seconds)
    for other in (wgpu_meshes, float_float_meshes):
        assert [m.triangle_count for m in other] == [m.triangle_count for m in meshes]
    single_s, _ = timed(lambda: [gl.generate_batch([k], planet) for k in keys[:sample]], repeat=1)
    # The CPU fallback on one thread and on every core, alternately (best of 3 each), byte for byte alike.
    single_thread, every_core = ReferenceBackend(threads=1), ReferenceBackend()
    numpy_s = threads_s = float("inf")
    for _ in range(3):
        seconds, ref = timed(lambda: single_thread.generate(keys[:sample], planet), repeat=1)
        numpy_s = min(numpy_s, seconds)
        seconds, threaded = timed(lambda: every_core.generate(keys[:sample], planet), repeat=1)
        threads_s = min(threads_s, seconds)
    assert digest(threaded) == digest(ref)
    assert [m.triangle_count for m in ref] == [m.triangle_count for m in meshes[:sample]]

    # The marching-cubes stage alone: GPU passes timed from finished densities (a sync after the
    # density pass), against scikit-image on the very same grids read back.
    grids = np.concatenate([gl.density_grids(keys[s : s + batch], planet) for s in range(0, len(keys), batch)])
    gl.profile = True

    def mc_stage():
        total = 0.0
        for start in range(0, len(keys), batch):
            gl.generate_batch(keys[start : start + batch], planet)
            total += gl.last.mesh_s
        return total

    mc_gpu_s = min(mc_stage() for _ in range(3))
    gl.profile = False
    try:
        from skimage.measure import marching_cubes

        def skimage_all():
            for g in grids:
                inner = g[1:-1, 1:-1, 1:-1]
                if inner.min() < 0 < inner.max():
                    marching_cubes(inner, level=0.0, method="lorensen")

        mc_skimage_s, _ = timed(skimage_all)
    except ImportError:
        mc_skimage_s = None
    return {
        "chunks": len(keys),
        "batch_chunks": batch,
        "triangles": int(sum(m.triangle_count for m in meshes)),
        "gpu_batch_s": batch_s,
        "gpu_batch_chunks_per_s": len(keys) / batch_s,
        "wgpu_batch_chunks_per_s": len(keys) / wgpu_s,
        "wgpu_vs_gpu": batch_s / wgpu_s,  # the goal: at least 0.5 (within 2x)
        "wgpu_float_float_chunks_per_s": len(keys) / float_float_s,  # no doubles: the Metal variant
        "gpu_single_chunks_per_s": sample / single_s,
        "numpy_chunks_per_s": sample / numpy_s,
        "numpy_threads": every_core.threads,
        "numpy_threads_chunks_per_s": sample / threads_s,
        "numpy_threads_speedup": numpy_s / threads_s,
        "gpu_vs_numpy": (len(keys) / batch_s) / (sample / numpy_s),
        "mc_gpu_s": mc_gpu_s,
        "mc_skimage_s": mc_skimage_s,
        "readback_share": readback_s / batch_s,
    }


def measure_shell_skip(count: int, batch: int) -> dict:
    """Density and total time for `count` chunks of the orbit test's plan (voxel 128, 8 rings), the noise
    evaluated everywhere against skipped far outside the surface shell; the meshes must be identical."""
    planet = replace(report_planet(7), voxel_size=128.0)
    keys = sorted(plan((55_000.0, 0.0, 0.0), planet, LodSettings(rings=8, max_levels=24)))
    keys = [keys[i] for i in np.random.default_rng(1).permutation(len(keys))[:count]]
    out = {}
    for name, steps in (("everywhere", None), ("skipped", SHELL_SKIP_STEPS)):
        gl = GlBackend(density_cache_chunks=0, shell_skip_steps=steps)
        try:
            gl.generate(keys[:batch], planet, batch)
            gl.profile = True
            total_s, (density_s, meshes) = timed(lambda gl=gl: _batches(gl, keys, planet, batch))
            out[name] = {"total_s": total_s, "density_s": density_s, "digest": digest(meshes)}
        finally:
            gl.close()
    assert out["everywhere"]["digest"] == out["skipped"]["digest"], "skipping the noise changed a mesh"
    return {"chunks": len(keys), **{f"{k}_{n}": v[k] for n, v in out.items() for k in ("total_s", "density_s")},
            "speedup": out["everywhere"]["total_s"] / out["skipped"]["total_s"]}


def _batches(gl: GlBackend, keys, planet, batch: int):
    """(seconds in the density pass, meshes) for keys generated in batches (needs gl.profile)."""
    density_s, meshes = 0.0, []
    for start in range(0, len(keys), batch):
        meshes += gl.generate_batch(keys[start : start + batch], planet)
        density_s += gl.last.density_s
    return density_s, meshes


def digest(meshes) -> str:
    h = hashlib.sha256()
    for m in meshes:
        for arr in (m.positions, m.normals, m.triangles):
            h.update(np.ascontiguousarray(arr).tobytes())
    return h.hexdigest()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--chunks", type=int, default=512)
    parser.add_argument("--batch", type=int, default=128)
    parser.add_argument("--sample", type=int, default=128, help="chunks timed for the single/numpy paths")
    args = parser.parse_args()
    gl = GlBackend(density_cache_chunks=0)  # repeats must pay for density each time, as a new chunk does
    webgpu = WgpuBackend(density_cache_chunks=0)
    float_float = WgpuBackend(density_cache_chunks=0, f64=False)
    try:
        four = measure(gl, webgpu, float_float, 4, args.chunks, args.batch, args.sample)
        eight = measure(gl, webgpu, float_float, 8, args.chunks, args.batch, args.sample)
    finally:
        device, wgpu_device = gl.name, webgpu.name
        for backend in (gl, webgpu, float_float):
            backend.close()
    skip = measure_shell_skip(args.chunks, 64)
    for name, row in (("4 octaves", four), ("8 octaves", eight)):
        print(f"{name}: {row['gpu_batch_chunks_per_s']:.0f} chunks/s batched, "
              f"{row['wgpu_batch_chunks_per_s']:.0f} on wgpu ({row['wgpu_vs_gpu']:.2f}x; "
              f"{row['wgpu_float_float_chunks_per_s']:.0f} without doubles), "
              f"{row['gpu_single_chunks_per_s']:.0f} single, {row['numpy_chunks_per_s']:.0f} numpy "
              f"({row['gpu_vs_numpy']:.1f}x), {row['numpy_threads_chunks_per_s']:.0f} numpy on "
              f"{row['numpy_threads']} threads ({row['numpy_threads_speedup']:.2f}x); "
              f"MC stage {row['mc_gpu_s'] * 1e3:.0f} ms GPU vs "
              f"{(row['mc_skimage_s'] or float('nan')) * 1e3:.0f} ms skimage; readback {row['readback_share']:.1%}")
    print(f"orbit plan, {skip['chunks']} chunks: density {skip['density_s_everywhere'] * 1e3:.0f} ms with the noise "
          f"everywhere, {skip['density_s_skipped'] * 1e3:.0f} ms skipped far from the shell; total "
          f"{skip['speedup']:.2f}x faster, identical meshes")
    print(json.dumps({"device": device, "wgpu_device": wgpu_device, **four, "octaves_8": eight, "shell_skip": skip}))


if __name__ == "__main__":
    main()

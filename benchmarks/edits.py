"""Sculpt edits: how fast a stamp shows, that it rebuilds nothing outside its bounds, what 1,000 edits
cost the density pass, and how a .blend holding 10,000 edits saves, loads and undoes.

- stamp_to_shown_ms: the default planet, the camera 150 units above its surface, refreshed; then one
  sphere stamp (a dig, and a raise) of radius 4 level-0 chunks at the ground under the camera (after a
  first stamp on the far side, which compiles the density pass with edits), from
  the operator call until the region meshes show it (background mode: the operator refreshes); and
  a brush-sized dig (radius 40, a third of a chunk), stamp_brush_ms, and the same dig rough
  (Roughness 0.7), stamp_brush_rough_ms.
- rebuilt_outside_bounds: chunks the stamp rebuilt whose sample box its bounds do not meet (brute force).
- density_cost_1000_edits: the density pass for the 64 level-0 chunks nearest a surface point, on
  the default planet holding 1,000 edits spread over its surface (radius 8 to 40, raises and digs
  alternating), over the same batch without edits; alternated side by side, medians.
- save_load_10000_s: saving and reopening a .blend whose planet holds 10,000 edits, until its
  settings (with the edits) are read back; undo_10000_s: an undo step over a stamp on top of them.

Usage: .venv/bin/python benchmarks/edits.py [--repeats 5]
Last line: JSON.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from tools import blender_session  # noqa: E402

CAMERA_HEIGHT = 150.0
STAMP_CHUNKS = 4  # the stamp's radius, in level-0 chunks
ROUGH_BRUSH = 0.7  # the rough brush dig's Roughness, beside the smooth one's


def mod(ext, name):
    return sys.modules[f"{ext.__name__}.{name}"]


def default_planet(bpy):
    bpy.ops.wm.read_homefile(use_empty=True)
    bpy.ops.planet.add(generate=False)
    obj = bpy.context.active_object
    obj.planet.atmosphere = obj.planet.clouds = False  # the geometry is what is measured
    return obj


def ground_below(bpy, obj, top):
    """Where the shown surface is, straight down from `top` (world space)."""
    from mathutils import Vector

    bpy.context.view_layer.update()
    hit, location, *_ = bpy.context.scene.ray_cast(bpy.context.evaluated_depsgraph_get(), Vector(top),
                                                   Vector((0.0, 0.0, -1.0)))
    if not hit:
        raise SystemExit("the camera sees no ground below it")
    return tuple(location)


def chunk_box_meets(key, lo, hi, voxel_size) -> bool:
    step, size = 1 << key[0], 16 << key[0]
    origin = np.array(key[1:], dtype=np.float64) * size
    a, b = (origin - step) * voxel_size, (origin + size + step) * voxel_size
    return bool(((a <= hi) & (b >= lo)).all())


def stamp_figures(bpy, ext, mode: str, radius_chunks: float = STAMP_CHUNKS, roughness: float = 0.0) -> dict:
    stream_mod = mod(ext, "schedule.stream")
    obj = default_planet(bpy)
    planet, _ = obj.planet.to_settings()
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    bpy.context.scene.collection.objects.link(cam)
    bpy.context.scene.camera = cam
    cam.location = (0.0, 0.0, planet.radius + planet.land_bound + CAMERA_HEIGHT)
    bpy.context.view_layer.objects.active = obj
    bpy.ops.planet.refresh()
    stream = stream_mod.existing_stream(obj.planet.uid)
    ground = ground_below(bpy, obj, cam.location)
    radius = radius_chunks * 16 * planet.voxel_size
    # A small dig far away first: the density pass with edits compiles once per process (about 1.5 s on
    # llvmpipe), which the first stamp of a session pays (first_stamp_ms) and no later one does.
    t0 = time.perf_counter()
    bpy.ops.planet.stamp(mode="SUBTRACT", source="POINT", location=(-ground[0], -ground[1], -ground[2]),
                         radius=20.0, strength=1.0, blend=0.0)
    first_ms = (time.perf_counter() - t0) * 1e3
    before = dict(stream.chunks)
    t0 = time.perf_counter()
    result = bpy.ops.planet.stamp(mode=mode, source="POINT", location=ground, radius=radius, strength=1.0,
                                  blend=2 * planet.voxel_size, roughness=roughness)
    seconds = time.perf_counter() - t0
    assert result == {"FINISHED"}
    planet, _ = obj.planet.to_settings()
    lo, hi = planet.edits.bounds_for(planet.voxel_size)
    rebuilt = [k for k, m in stream.chunks.items() if before.get(k) is not m]
    outside = [k for k in rebuilt if not chunk_box_meets(k, lo[-1], hi[-1], planet.voxel_size)]
    return {"ms": seconds * 1e3, "first_stamp_ms": first_ms, "rebuilt": len(rebuilt),
            "rebuilt_outside_bounds": len(outside),
            "plan_chunks": len(stream.plan), "levels_rebuilt": sorted({k[0] for k in rebuilt})}


def spread_edits(ext, planet, count: int, seed: int = 7) -> np.ndarray:
    make_edit = mod(ext, "core.edits").make_edit
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(count, 3))
    points = points / np.linalg.norm(points, axis=1, keepdims=True) * planet.radius
    radii = rng.uniform(8.0, 40.0, count)
    return np.array([make_edit("ADD" if i % 2 else "SUBTRACT", p, float(r), 1.0, 4.0)
                     for i, (p, r) in enumerate(zip(points, radii))])


def density_cost(ext, repeats: int) -> dict:
    settings = mod(ext, "core.settings")
    edits_mod = mod(ext, "core.edits")
    lod = mod(ext, "lod")
    chunk_origin = mod(ext, "core.chunks").chunk_origin
    gl = mod(ext, "gpu.gl_backend")
    plain = settings.PlanetSettings()
    edited = settings.PlanetSettings(edits=edits_mod.Edits(spread_edits(ext, plain, 1000)))
    viewer = (0.0, 0.0, plain.radius + plain.land_bound)
    keys = sorted((k for k in lod.plan(viewer, plain, settings.LodSettings()) if k[0] == 0),
                  key=lambda k: np.linalg.norm(np.array(chunk_origin(k)) * plain.voxel_size - viewer))[:64]
    touched = sum(1 for t in edits_mod.touching(keys, edited.edits, plain.voxel_size) if len(t))
    backend = gl.GlBackend()
    times = {"plain": [], "edited": []}
    try:
        for planet in (plain, edited):  # compile both shader paths first
            backend.density_grids(keys, planet)
        for _ in range(repeats):
            for name, planet in (("plain", plain), ("edited", edited)):
                t0 = time.perf_counter()
                backend.density_grids(keys, planet)
                times[name].append(time.perf_counter() - t0)
    finally:
        backend.close()
    plain_s, edited_s = statistics.median(times["plain"]), statistics.median(times["edited"])
    return {"density_cost_1000_edits": edited_s / plain_s, "density_plain_ms": plain_s * 1e3,
            "density_1000_edits_ms": edited_s * 1e3, "batch_chunks": len(keys), "batch_chunks_with_edits": touched}


def save_load(bpy, ext) -> dict:
    sculpt = mod(ext, "scene.sculpt")
    obj = default_planet(bpy)
    planet, _ = obj.planet.to_settings()
    rows = spread_edits(ext, planet, 10_000)
    sculpt.add_stamps(obj, rows, show=False)
    name, digest = obj.name, obj.planet.to_settings()[0].edits.digest
    path = Path(tempfile.mkdtemp(prefix="voxel-planets-edits-")) / "edits.blend"
    t0 = time.perf_counter()
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    t1 = time.perf_counter()
    bpy.ops.wm.open_mainfile(filepath=str(path))
    mod(ext, "properties.edits")._decoded.clear()  # read from the file, not from memory
    edits = bpy.data.objects[name].planet.to_settings()[0].edits
    t2 = time.perf_counter()
    assert edits.digest == digest and len(edits) == 10_000
    obj = bpy.data.objects[name]
    bpy.context.view_layer.objects.active = obj
    bpy.ops.ed.undo_push(message="10,000 edits")
    t3 = time.perf_counter()
    sculpt.stamp(obj, "ADD", (0.0, 0.0, planet.radius), 20.0, show=False)
    t4 = time.perf_counter()
    bpy.ops.ed.undo_push(message="stamp")
    bpy.ops.ed.undo()
    t5 = time.perf_counter()
    assert len(bpy.data.objects[name].planet.to_settings()[0].edits) == 10_000
    return {"save_load_10000_s": t2 - t0, "save_10000_s": t1 - t0, "load_10000_s": t2 - t1,
            "stamp_on_10000_ms": (t4 - t3) * 1e3, "undo_10000_s": t5 - t4, "file_mb": path.stat().st_size / 1e6}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    ext, _ = blender_session.start(ROOT / "out" / "edits-user")
    import bpy

    api = mod(ext, "gpu.api")
    out = {"device": None}
    for mode in ("SUBTRACT", "ADD"):
        row = stamp_figures(bpy, ext, mode)
        print(f"{mode.lower():8s} stamp: {row['ms']:.0f} ms, {row['rebuilt']} chunks rebuilt "
              f"(levels {row['levels_rebuilt']}), {row['rebuilt_outside_bounds']} outside its bounds", flush=True)
        out[f"stamp_{mode.lower()}"] = row
    brush = stamp_figures(bpy, ext, "SUBTRACT", 40.0 / (16 * 8.0))
    print(f"brush dig (radius 40): {brush['ms']:.0f} ms, {brush['rebuilt']} chunks rebuilt", flush=True)
    out["stamp_brush"] = brush
    out["stamp_brush_ms"] = brush["ms"]
    rough = stamp_figures(bpy, ext, "SUBTRACT", 40.0 / (16 * 8.0), roughness=ROUGH_BRUSH)
    print(f"rough brush dig (roughness {ROUGH_BRUSH}): {rough['ms']:.0f} ms, {rough['rebuilt']} chunks rebuilt, "
          f"{rough['rebuilt_outside_bounds']} outside its bounds", flush=True)
    out["stamp_brush_rough"] = rough
    out["stamp_brush_rough_ms"] = rough["ms"]
    out["rebuilt_outside_bounds_rough"] = rough["rebuilt_outside_bounds"]
    out["device"] = api.backend_status()
    out["stamp_to_shown_ms"] = out["stamp_subtract"]["ms"]
    out["rebuilt_outside_bounds"] = max(out[f"stamp_{m}"]["rebuilt_outside_bounds"] for m in ("subtract", "add"))
    out.update(density_cost(ext, args.repeats))
    print(f"density pass: {out['density_plain_ms']:.0f} ms plain, {out['density_1000_edits_ms']:.0f} ms with "
          f"1,000 edits ({out['batch_chunks_with_edits']} of {out['batch_chunks']} chunks touched): "
          f"{out['density_cost_1000_edits']:.2f}x", flush=True)
    out.update(save_load(bpy, ext))
    print(f"10,000 edits: save {out['save_10000_s']:.3f} s, load {out['load_10000_s']:.3f} s, a stamp on top "
          f"{out['stamp_on_10000_ms']:.1f} ms, undo {out['undo_10000_s']:.3f} s, file {out['file_mb']:.1f} MB",
          flush=True)
    print(json.dumps(out))


if __name__ == "__main__":
    main()

"""Rendered frames of the orbit test's planet: the whole planet from far away, and the terrain close up
from the orbit's camera (5,000 above the surface) looking at the horizon.

Usage: .venv/bin/python benchmarks/orbit_frames.py [--voxel 32] [--samples 16]
Writes docs/orbit_far.png and docs/orbit_close.png.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from tools import blender_session  # noqa: E402

RADIUS = 50_000.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--voxel", type=float, default=32.0)
    parser.add_argument("--samples", type=int, default=16)
    parser.add_argument("--size", type=int, nargs=2, default=(640, 360))
    args = parser.parse_args()
    ext, _ = blender_session.start(ROOT / "out" / "frames-user")
    import bpy
    from mathutils import Vector

    refresh = sys.modules[f"{ext.__name__}.scene.refresh"]
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    cam.data.clip_end = 1e6
    cam.data.clip_start = 1.0
    scene.collection.objects.link(cam)
    scene.camera = cam
    sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", "SUN"))
    sun.data.energy = 3.0
    scene.collection.objects.link(sun)
    world = bpy.data.worlds.new("Space")
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.004, 0.006, 0.012, 1)
    scene.world = world
    scene.render.engine = "CYCLES"
    scene.cycles.samples = args.samples
    scene.render.resolution_x, scene.render.resolution_y = args.size

    bpy.ops.planet.add(radius=RADIUS, generate=False, frame_camera=False)
    obj = bpy.context.active_object
    p = obj.planet
    p.voxel_size, p.seed, p.octaves, p.frequency = args.voxel, 1234, 7, 1 / 4000
    p.amplitude, p.min_height = 1500.0, 0.2

    shots = {
        "orbit_far": (Vector((1.0, -0.35, 0.45)).normalized() * RADIUS * 4.0, Vector((0, 0, 0))),
        "orbit_close": (Vector((RADIUS + 5000.0, 0, 0)),
                        Vector((RADIUS * math.cos(0.14), RADIUS * math.sin(0.14), 2500.0))),
    }
    for name, (eye, target) in shots.items():
        cam.location = eye
        cam.rotation_euler = (target - eye).to_track_quat("-Z", "Y").to_euler()
        sun.rotation_euler = (-eye).to_track_quat("-Z", "Y").to_euler()
        sun.rotation_euler.z += math.radians(50)
        bpy.context.view_layer.update()
        report = refresh.refresh_planet(obj, scene, deterministic=True)
        scene.render.filepath = str(ROOT / "docs" / f"{name}.png")
        t0 = time.perf_counter()
        bpy.ops.render.render(write_still=True)
        print(f"{name}: {report.message()}; render {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main()

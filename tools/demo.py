"""The main job: a default planet built, saved and rendered headless through the installed extension.

Runs on the bpy module with a throwaway Blender user directory under out/, so it never touches the
user's own Blender configuration. Usage: .venv/bin/python tools/demo.py [--samples N] [--size W H]
"""

from __future__ import annotations

import argparse
import math
import os
import shutil
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "out"
USER_DIR = OUT / "blender-user"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=32)
    parser.add_argument("--size", type=int, nargs=2, default=(960, 540))
    args = parser.parse_args()

    shutil.rmtree(USER_DIR, ignore_errors=True)
    os.environ["BLENDER_USER_RESOURCES"] = str(USER_DIR)  # before bpy is imported
    sys.path.insert(0, str(ROOT))
    from tools.build_extension import build

    t0 = time.perf_counter()
    zips = build()
    print(f"built {len(zips)} zips in {time.perf_counter() - t0:.1f} s")

    import bpy  # noqa: I001 - bpy first: it puts addon_utils on sys.path

    import addon_utils

    bpy.context.preferences.system.use_online_access = False
    bpy.context.preferences.use_preferences_save = False
    linux = next(z for z in zips if "linux_x64" in z.name)
    bpy.ops.extensions.package_install_files(filepath=str(linux), repo="user_default", enable_on_install=True)
    module = "bl_ext.user_default.voxel_planets"
    if not all(addon_utils.check(module)):
        raise SystemExit(f"the extension did not install/enable from {linux}")
    print(f"installed {linux.name}")

    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    setup_scene(scene)

    t1 = time.perf_counter()
    result = bpy.ops.planet.add()
    if result != {"FINISHED"}:
        raise SystemExit(f"planet.add returned {result}")
    planet = bpy.context.active_object
    chunks = [o for o in bpy.data.objects if o.get("voxel_planet_uid") == planet.planet.uid]
    tris = sum(len(o.data.polygons) for o in chunks)
    print(f"planet generated in {time.perf_counter() - t1:.1f} s: {len(chunks)} objects, {tris:,} triangles")
    if not tris:
        raise SystemExit("the planet has no triangles")

    OUT.mkdir(exist_ok=True)
    bpy.ops.wm.save_as_mainfile(filepath=str(OUT / "planet.blend"))
    scene.render.filepath = str(OUT / "planet.png")
    scene.render.resolution_x, scene.render.resolution_y = args.size
    scene.cycles.samples = args.samples
    t2 = time.perf_counter()
    bpy.ops.render.render(write_still=True)
    print(f"rendered {OUT / 'planet.png'} in {time.perf_counter() - t2:.1f} s")
    print(f"saved {OUT / 'planet.blend'}")


def setup_scene(scene) -> None:
    import bpy

    radius = 2000.0
    cam_data = bpy.data.cameras.new("Camera")
    cam_data.lens = 35
    cam_data.clip_end = 100000
    cam = bpy.data.objects.new("Camera", cam_data)
    scene.collection.objects.link(cam)
    scene.camera = cam
    distance = radius * 1.9
    cam.location = (distance * math.cos(math.radians(20)), -distance * math.sin(math.radians(20)) * 0.2,
                    distance * math.sin(math.radians(35)))
    direction = -cam.location.copy()
    cam.rotation_euler = direction.to_track_quat("-Z", "Y").to_euler()

    sun_data = bpy.data.lights.new("Sun", "SUN")
    sun_data.energy = 4.0
    sun = bpy.data.objects.new("Sun", sun_data)
    sun.rotation_euler = (math.radians(50), math.radians(10), math.radians(-40))
    scene.collection.objects.link(sun)

    world = bpy.data.worlds.new("Space")
    if not world.use_nodes:
        world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.005, 0.007, 0.015, 1)
    scene.world = world
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.render.image_settings.file_format = "PNG"


if __name__ == "__main__":
    main()

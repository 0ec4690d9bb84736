"""The main job: a default planet built, saved and rendered headless through the installed extension.

Runs on the bpy module with a throwaway Blender user directory under out/, so it never touches the
user's own Blender configuration. Usage: .venv/bin/python tools/demo.py [--samples N] [--size W H]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SUN_FROM_VIEW_DEG = 75.0  # between the view direction and the light: a lit disc with a terminator
OUT = ROOT / "out"
USER_DIR = OUT / "blender-user"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=32)
    parser.add_argument("--size", type=int, nargs=2, default=(960, 540))
    args = parser.parse_args()

    sys.path.insert(0, str(ROOT))
    from tools import blender_session

    t0 = time.perf_counter()
    _, linux = blender_session.start(USER_DIR, disk_cache=True)
    print(f"built and installed {linux.name} in {time.perf_counter() - t0:.1f} s")
    import bpy

    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    setup_scene(scene)

    t1 = time.perf_counter()
    result = bpy.ops.planet.add(frame_camera=False)  # the scene above frames it as the picture wants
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
    """The picture: the planet seen from 4 radii, lit by a sun 75° from the view direction so the
    terminator crosses the disc, against black space, in AgX with denoising."""
    from mathutils import Vector

    from tools import render_scene

    radius = 2000.0
    eye = Vector((1.0, -0.35, 0.45)).normalized() * radius * 4.0
    render_scene.add_camera(scene, eye, lens=36, clip_end=100000)
    render_scene.add_sun(scene, render_scene.sun_from(eye, SUN_FROM_VIEW_DEG, 25.0), energy=4.0)
    render_scene.plain_world(scene, (0.0, 0.0, 0.0, 1))
    render_scene.film(scene)


if __name__ == "__main__":
    main()

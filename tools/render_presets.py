"""Render every shipped planet preset and put the pictures side by side in docs/presets.png.

Usage: .venv/bin/python tools/render_presets.py [--size 256] [--samples 16]
The tests use render_preset() at 128x128 with a few samples.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PRESETS = ("Earth-like", "Moon", "Ice world", "Desert", "Lava")


def preset_file(name: str) -> Path:
    """Where the installed extension keeps the preset `name` (its own user directory)."""
    import sys

    suffix = "voxel_planets.operators.planet_presets"
    module = next(m for name, m in list(sys.modules.items()) if name.endswith(suffix))
    return module.preset_path(name)


def render_preset(name: str, path: Path, size: int = 128, samples: int = 4):
    """Fresh scene, a planet with preset `name`, camera and sun; renders to path. Returns the planet."""
    import bpy
    from mathutils import Vector

    from tools import render_scene

    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    bpy.ops.planet.add(generate=False, frame_camera=False, add_sun=False, space_world=False)
    planet = bpy.context.active_object
    bpy.ops.script.execute_preset(filepath=str(preset_file(name)), menu_idname="PLANET_MT_presets")
    radius = planet.planet.radius
    eye = Vector((1.0, -0.4, 0.5)).normalized() * radius * 3.2
    render_scene.add_camera(scene, eye, clip_end=radius * 20)
    sun_rotation = (-eye).to_track_quat("-Z", "Y").to_euler()
    sun_rotation.z += math.radians(35)
    render_scene.add_sun(scene, sun_rotation)
    render_scene.plain_world(scene, (0.0, 0.0, 0.0, 1))
    bpy.context.view_layer.update()
    bpy.ops.planet.refresh()
    scene.render.engine = "CYCLES"
    scene.cycles.samples = samples
    scene.render.resolution_x = scene.render.resolution_y = size
    scene.render.filepath = str(path)
    bpy.ops.render.render(write_still=True)
    return planet


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=256)
    parser.add_argument("--samples", type=int, default=16)
    args = parser.parse_args()
    sys.path.insert(0, str(ROOT))
    from PIL import Image

    from tools import blender_session

    blender_session.start(ROOT / "out" / "presets-user")
    out = ROOT / "out" / "presets"
    out.mkdir(parents=True, exist_ok=True)
    tiles = []
    for name in PRESETS:
        path = out / f"{name}.png"
        render_preset(name, path, args.size, args.samples)
        tiles.append(Image.open(path).convert("RGB"))
    sheet = Image.new("RGB", (args.size * len(tiles), args.size))
    for i, tile in enumerate(tiles):
        sheet.paste(tile, (i * args.size, 0))
    sheet.save(ROOT / "docs" / "presets.png")
    print(ROOT / "docs" / "presets.png")


if __name__ == "__main__":
    main()

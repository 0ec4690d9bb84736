"""Render terrain straddling a LOD boundary, with and without transition cells, and count the pixels
where the background shows through the surface. Writes docs/seams.png (cracks in magenta).
Usage: .venv/bin/python tools/render_seams.py [--width 480] [--samples 16]
The tests use render_seam() small, with a few samples.

Seen from outside, a closed surface is hit on a front face first. The planet's backfaces are made
transparent here, so a ray that slips through a crack crosses the planet and reaches the (transparent)
film: every see-through pixel is a hole in the surface.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
RADIUS, VOXEL, AMPLITUDE = 300.0, 4.0, 40.0
# Looking across the edge of the finest level's cube (rings 1), which runs through the frame.
CAMERA = (20.0, -85.0, 370.0)
TARGET = (0.0, -72.0, 307.0)


def _see_through_backfaces(material) -> None:
    nodes, links = material.node_tree.nodes, material.node_tree.links
    output = next(n for n in nodes if n.type == "OUTPUT_MATERIAL")
    surface = output.inputs["Surface"].links[0].from_socket
    geometry = nodes.new("ShaderNodeNewGeometry")
    clear = nodes.new("ShaderNodeBsdfTransparent")
    mix = nodes.new("ShaderNodeMixShader")
    links.new(geometry.outputs["Backfacing"], mix.inputs["Fac"])
    links.new(surface, mix.inputs[1])
    links.new(clear.outputs["BSDF"], mix.inputs[2])
    links.new(mix.outputs["Shader"], output.inputs["Surface"])


def render_seam(path: Path, transition_cells: bool, width: int = 192, samples: int = 4) -> float:
    """Fresh scene, a rough planet, a camera low over a LOD boundary; renders RGBA to path and returns
    the fraction of pixels the background shows through."""
    import bpy
    import numpy as np

    from tools import render_scene

    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    bpy.ops.planet.add(radius=RADIUS, generate=False, frame_camera=False, add_sun=False, space_world=False)
    planet = bpy.context.active_object
    props = planet.planet
    props.voxel_size, props.amplitude, props.frequency, props.octaves = VOXEL, AMPLITUDE, 1 / 90, 5
    props.seed, props.min_height, props.rings, props.ocean = 7, 0.2, 1, False
    # The bare ground of plain fBm: nothing between the camera and a crack, nothing in a crack's place.
    props.atmosphere = props.clouds = props.continents = props.ridges = props.erosion = False
    props.transition_cells = transition_cells
    render_scene.add_camera(scene, CAMERA, TARGET, lens=30)
    render_scene.add_sun(scene, (math.radians(40), math.radians(20), math.radians(30)))
    render_scene.plain_world(scene, (0.05, 0.05, 0.08, 1))
    bpy.context.view_layer.update()
    bpy.ops.planet.refresh()
    from importlib import import_module

    package = type(props).__module__.rsplit(".", 2)[0]  # the extension: <package>.properties.planet
    material = import_module(f"{package}.material.surface")
    _see_through_backfaces(material.surface_material(planet))
    scene.render.engine = "CYCLES"
    scene.cycles.samples = samples
    scene.cycles.use_denoising = False
    scene.render.film_transparent = True
    scene.render.resolution_x, scene.render.resolution_y = width, width * 9 // 16
    scene.render.image_settings.color_mode = "RGBA"
    scene.render.filepath = str(path)
    bpy.ops.render.render(write_still=True)
    from PIL import Image

    alpha = np.asarray(Image.open(path).convert("RGBA"), dtype=np.float64)[..., 3] / 255.0
    return float((alpha < 0.999).mean())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--width", type=int, default=480)
    parser.add_argument("--samples", type=int, default=16)
    args = parser.parse_args()
    sys.path.insert(0, str(ROOT))
    from PIL import Image

    from tools import blender_session

    blender_session.start(ROOT / "out" / "seams-user")
    out = ROOT / "out" / "seams"
    out.mkdir(parents=True, exist_ok=True)
    tiles, figures = [], {}
    for on in (False, True):
        path = out / f"seams_{'on' if on else 'off'}.png"
        figures["with_cells" if on else "without_cells"] = render_seam(path, on, args.width, args.samples)
        image = Image.open(path).convert("RGBA")
        backdrop = Image.new("RGBA", image.size, (255, 0, 255, 255))  # cracks show magenta
        tiles.append(Image.alpha_composite(backdrop, image).convert("RGB"))
    sheet = Image.new("RGB", (tiles[0].width * 2 + 8, tiles[0].height), (255, 255, 255))
    sheet.paste(tiles[0], (0, 0))
    sheet.paste(tiles[1], (tiles[0].width + 8, 0))
    sheet.save(ROOT / "docs" / "seams.png")
    print({k: f"{v:.2%}" for k, v in figures.items()})


if __name__ == "__main__":
    main()

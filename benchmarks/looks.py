"""What the default planet looks like, measured: small Cycles frames of the planet `Add › Voxel Planet`
makes, through the installed extension, and numbers a reviewer can check against the picture.

- relief_ratio, ocean_fraction: (max − min surface radius) / R, and the share of the surface below sea
  level, over random directions (benchmarks/terrain_stats.py).
- limb_blue_ratio: mean blue ÷ mean red over the sunlit annulus just outside the disc (the air's glow);
  limb_minus_centre_blueness: blue ÷ red at the limb minus the same at the disc's centre.
- polar_snow_share: share of land pixels above 70° latitude, seen from over the pole, that are snow;
  equator_snow_share: the same below 30° seen from over the equator, peaks (height ≥ 0.7) left out.
  Snow is what the material's snow mask says at that pixel (a render of the mask); land and latitude
  come from the ray through the pixel and the density field.
- ocean_bgr: whether sea pixels (clouds off) average blue > green > red.
- detail_ratio: mean |Laplacian| of luminance over land in a close-up, bump on ÷ off.
- erosion_slope_ratio: mean slope of the lowest land quartile ÷ the highest, erosion on (and off).
- atmosphere_cost_ratio: Cycles time with the atmosphere ÷ without, same frame, alternated runs.

Usage: .venv/bin/python benchmarks/looks.py [--size 240] [--samples 16]
Writes out/looks/*.png; last line: JSON.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from tools import blender_session  # noqa: E402
from tools.look_measures import aim, laplacian, mask_render, pixel_rays, render, sphere_hits, surface_classes  # noqa: E402

OUT = ROOT / "out" / "looks"
USER_DIR = ROOT / "out" / "looks-user"
PEAK_HEIGHT = 0.7  # heights above this (share of the terrain's reach) count as peaks


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=240)
    parser.add_argument("--samples", type=int, default=16)
    args = parser.parse_args()

    blender_session.start(USER_DIR)
    import bpy
    from mathutils import Vector

    from benchmarks import terrain_stats
    from tools import render_scene

    OUT.mkdir(parents=True, exist_ok=True)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.resolution_x = scene.render.resolution_y = args.size
    cam = render_scene.add_camera(scene, (0, -8000, 0), clip_end=100000)
    render_scene.add_sun(scene, (0, 0, 0), energy=4.0).name = "Sun"
    render_scene.plain_world(scene, (0, 0, 0, 1))
    render_scene.film(scene)
    if bpy.ops.planet.add(frame_camera=False) != {"FINISHED"}:
        raise SystemExit("planet.add failed")
    obj = bpy.context.active_object
    props = obj.planet
    planet, _ = props.to_settings(render=True)
    sea = props.ocean_level
    R = planet.radius
    results: dict = {}
    radii = terrain_stats.surface_radii(planet, terrain_stats.directions(3000))
    results["relief_ratio"] = round(terrain_stats.relief_ratio(planet, radii), 4)
    results["ocean_fraction"] = round(terrain_stats.ocean_fraction(planet, radii, sea), 3)

    # The whole disc, sun 75° from the view: the limb.
    eye = Vector((1.0, -0.35, 0.45)).normalized() * R * 4.0
    aim(scene, cam, eye)
    disc, _ = render(scene, OUT / "disc.png", args.samples)
    origins, dirs = pixel_rays(scene, cam)
    points, hit, closest = sphere_hits(origins, dirs, R)
    sun_dir = np.array(scene.objects["Sun"].matrix_world.to_3x3() @ Vector((0, 0, 1)))
    b = np.einsum("...i,...i->...", origins, dirs)
    nearest = origins - dirs * b[..., None]  # the point of each ray closest to the centre
    lit = np.einsum("...i,i->...", nearest, sun_dir) > 0
    shell = R * props.atmosphere_thickness
    annulus = (closest > planet.outer_radius + 2.0) & (closest < R + 0.5 * shell) & lit
    centre = hit & (closest < 0.3 * R)
    eps = 1e-4
    limb = float(disc[annulus][:, 2].mean() / max(disc[annulus][:, 0].mean(), eps))
    middle = float(disc[centre][:, 2].mean() / max(disc[centre][:, 0].mean(), eps))
    results["limb_blue_ratio"] = round(limb, 3)
    results["limb_minus_centre_blueness"] = round(limb - middle, 3)

    # The atmosphere's cost: the same frame with and without, alternated.
    times = {True: [], False: []}
    for on in (False, True, False, True):
        props.atmosphere = on
        times[on].append(render(scene, OUT / f"cost_{int(on)}.png", args.samples)[1])
    props.atmosphere = True
    results["atmosphere_cost_ratio"] = round(min(times[True]) / min(times[False]), 3)
    results["render_s"] = round(min(times[True]), 2)

    # Snow at the pole and at the equator, and the sea's color (clouds off: the ground is measured).
    props.clouds = False
    for name, eye in (("pole", Vector((0.05, -0.05, 1.0)) * R * 2.6), ("equator", Vector((1.0, -0.2, 0.0)) * R * 2.6)):
        aim(scene, cam, eye)
        picture, _ = render(scene, OUT / f"{name}.png", args.samples)
        snow = mask_render(scene, obj, "Snow Mask", OUT / f"{name}_snow.png") > 0.5
        origins, dirs = pixel_rays(scene, cam)
        points, hit, _ = sphere_hits(origins, dirs, R + sea)
        lat, land, height = surface_classes(points, hit, planet, sea)
        if name == "pole":
            region = land & (np.abs(lat) > math.radians(70))
            results["polar_snow_share"] = round(float(snow[region].mean()), 3) if region.any() else None
            results["polar_land_pixels"] = int(region.sum())
        else:
            region = land & (np.abs(lat) < math.radians(30)) & (height < PEAK_HEIGHT)
            results["equator_snow_share"] = round(float(snow[region].mean()), 3) if region.any() else None
            results["equator_land_pixels"] = int(region.sum())
            sea_pixels = hit & ~land & (np.einsum("...i,i->...", points, sun_dir) > 0)
            r, g, b_ = (float(picture[sea_pixels][:, i].mean()) for i in range(3))
            results["ocean_bgr"] = bool(b_ > g > r)
            results["ocean_rgb"] = [round(r, 3), round(g, 3), round(b_, 3)]

    # A close-up of land, bump on and off, lit from low (denoising off: it would smooth the bump away).
    rng = np.random.default_rng(4)
    candidates = rng.normal(size=(4000, 3))
    candidates /= np.linalg.norm(candidates, axis=1, keepdims=True)
    candidates = candidates[np.abs(candidates[:, 2]) < 0.5]
    radii = terrain_stats.surface_radii(planet, candidates)
    target = candidates[int(np.argmax(radii > R + sea + 0.4 * planet.noise.elevation_bound))]
    ground = Vector(target) * (R + sea)
    eye = ground + Vector(target) * 260.0 + Vector(np.cross(target, (0, 0, 1))).normalized() * 140.0
    aim(scene, cam, eye, ground, lens=30.0)
    props.atmosphere = False
    lums = {}
    strength = props.detail_strength
    for on in (True, False):
        props.detail_strength = strength if on else 0.0
        picture, _ = render(scene, OUT / f"closeup_{int(on)}.png", 4 * args.samples, denoise=False)
        lums[on] = picture @ np.array([0.2126, 0.7152, 0.0722])
    props.detail_strength = strength
    origins, dirs = pixel_rays(scene, cam)
    points, hit, _ = sphere_hits(origins, dirs, R + sea)
    _, land, _ = surface_classes(points, hit, planet, sea)
    inner = land[1:-1, 1:-1]
    on, off = (float(laplacian(lums[k])[inner].mean()) for k in (True, False))
    results["detail_ratio"] = round(on / off, 3)
    results["closeup_land_pixels"] = int(inner.sum())

    results.update(terrain_stats.erosion_slope_ratios(planet))
    results["machine"] = "Cycles CPU, " + str(args.size) + " px, " + str(args.samples) + " samples"
    results["bpy"] = bpy.app.version_string
    print(json.dumps(results))


if __name__ == "__main__":
    main()
    blender_session.finish()

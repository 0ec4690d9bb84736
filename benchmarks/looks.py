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
- detail_ratio: mean |Laplacian| of luminance over land in a close-up, bump on ÷ off (Ground Detail
  off in both: benchmarks/ground.py measures it).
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
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from tools import blender_session  # noqa: E402
from tools.look_measures import aim, laplacian, mask_render, pixel_rays, render, sphere_hits, surface_classes  # noqa: E402

OUT = ROOT / "out" / "looks"
USER_DIR = ROOT / "out" / "looks-user"
PEAK_HEIGHT = 0.7  # heights above this (share of the terrain's reach) count as peaks


PARTS = ("terrain", "limb", "cost", "snow", "detail", "erosion")


class Session:
    """The scene every part renders: the default planet, a camera, a sun, black space."""

    def __init__(self, size: int, samples: int):
        import bpy

        from tools import render_scene

        bpy.ops.wm.read_homefile(use_empty=True)  # (factory settings would disable the extension)
        self.scene = bpy.context.scene
        self.scene.render.resolution_x = self.scene.render.resolution_y = size
        self.samples = samples
        self.cam = render_scene.add_camera(self.scene, (0, -8000, 0), clip_end=100000)
        render_scene.add_sun(self.scene, (0, 0, 0), energy=4.0).name = "Sun"
        render_scene.plain_world(self.scene, (0, 0, 0, 1))
        render_scene.film(self.scene)
        if bpy.ops.planet.add(frame_camera=False) != {"FINISHED"}:
            raise SystemExit("planet.add failed")
        self.obj = bpy.context.active_object
        self.props = self.obj.planet
        self.planet, _ = self.props.to_settings(render=True)
        self.sea = self.props.ocean_level

    def sun_dir(self) -> np.ndarray:
        return np.array(self.scene.objects["Sun"].matrix_world.to_3x3().col[2])


def measure_terrain(s: Session) -> dict:
    from benchmarks import terrain_stats

    radii = terrain_stats.surface_radii(s.planet, terrain_stats.directions(3000))
    return {"relief_ratio": round(terrain_stats.relief_ratio(s.planet, radii), 4),
            "ocean_fraction": round(terrain_stats.ocean_fraction(s.planet, radii, s.sea), 3)}


def measure_limb(s: Session) -> dict:
    """The whole disc, the sun 75° from the view: blue over red just outside the lit limb."""
    from mathutils import Vector

    R = s.planet.radius
    aim(s.scene, s.cam, Vector((1.0, -0.35, 0.45)).normalized() * R * 4.0, lens=75.0)  # the disc fills the frame
    disc, _ = render(s.scene, OUT / "disc.png", s.samples)
    origins, dirs = pixel_rays(s.scene, s.cam)
    _, hit, closest = sphere_hits(origins, dirs, R)
    nearest = origins - dirs * np.einsum("...i,...i->...", origins, dirs)[..., None]  # closest to the centre
    lit = np.einsum("...i,i->...", nearest, s.sun_dir()) > 0
    shell = R * s.props.atmosphere_thickness
    annulus = (closest > s.planet.outer_radius + 2.0) & (closest < R + 0.7 * shell) & lit
    centre = hit & (closest < 0.3 * R)
    limb = float(disc[annulus][:, 2].mean() / max(disc[annulus][:, 0].mean(), 1e-4))
    middle = float(disc[centre][:, 2].mean() / max(disc[centre][:, 0].mean(), 1e-4))
    return {"limb_blue_ratio": round(limb, 3), "limb_minus_centre_blueness": round(limb - middle, 3),
            "limb_pixels": int(annulus.sum())}


def measure_cost(s: Session) -> dict:
    """The same frame with and without the atmosphere, alternated; the fastest of each."""
    from mathutils import Vector

    aim(s.scene, s.cam, Vector((1.0, -0.35, 0.45)).normalized() * s.planet.radius * 4.0)
    times = {True: [], False: []}
    for on in (False, True, False, True):
        s.props.atmosphere = on
        times[on].append(render(s.scene, OUT / f"cost_{int(on)}.png", s.samples)[1])
    s.props.atmosphere = True
    return {"atmosphere_cost_ratio": round(min(times[True]) / min(times[False]), 3),
            "render_s": round(min(times[True]), 2)}


def measure_snow(s: Session) -> dict:
    """Snow at the pole and on the equator's lowlands, and the sea's color (clouds off: the ground)."""
    from mathutils import Vector

    R, results = s.planet.radius, {}
    clouds, s.props.clouds = s.props.clouds, False
    for name, eye in (("pole", Vector((0.05, -0.05, 1.0)) * R * 2.6), ("equator", Vector((1.0, -0.2, 0.0)) * R * 2.6)):
        aim(s.scene, s.cam, eye)
        picture, _ = render(s.scene, OUT / f"{name}.png", s.samples)
        snow = mask_render(s.scene, s.obj, "Snow Mask", OUT / f"{name}_snow.png") > 0.5
        origins, dirs = pixel_rays(s.scene, s.cam)
        points, hit, _ = sphere_hits(origins, dirs, R + s.sea)
        lat, land, height = surface_classes(points, hit, s.planet, s.sea)
        if name == "pole":
            region = land & (np.abs(lat) > math.radians(70))
            results["polar_snow_share"] = round(float(snow[region].mean()), 3) if region.any() else None
            results["polar_land_pixels"] = int(region.sum())
        else:
            region = land & (np.abs(lat) < math.radians(30)) & (height < PEAK_HEIGHT)
            results["equator_snow_share"] = round(float(snow[region].mean()), 3) if region.any() else None
            results["equator_land_pixels"] = int(region.sum())
            sea_pixels = hit & ~land & (np.einsum("...i,i->...", points, s.sun_dir()) > 0)
            r, g, b = (float(picture[sea_pixels][:, i].mean()) for i in range(3))
            results["ocean_bgr"] = bool(b > g > r)
            results["ocean_rgb"] = [round(r, 3), round(g, 3), round(b, 3)]
    s.props.clouds = clouds
    return results


def measure_detail(s: Session) -> dict:
    """A close-up of the highest land near the equator, bump on and off (no denoising: it would
    smooth the bump away), air, clouds and Ground Detail off (benchmarks/ground.py measures that)."""
    from mathutils import Vector

    from benchmarks import terrain_stats

    R = s.planet.radius
    candidates = terrain_stats.directions(4000, seed=4)
    candidates = candidates[np.abs(candidates[:, 2]) < 0.5]
    radii = terrain_stats.surface_radii(s.planet, candidates)
    target = candidates[int(np.argmax(radii))]
    ground = Vector(target) * float(radii.max())
    eye = ground + Vector(target) * 160.0 + Vector(np.cross(target, (0, 0, 1))).normalized() * 120.0
    aim(s.scene, s.cam, eye, ground, lens=30.0)
    air, clouds, ground_detail = s.props.atmosphere, s.props.clouds, s.props.ground_detail
    s.props.atmosphere = s.props.clouds = False
    s.props.ground_detail = 0.0
    lums = {}
    strength = s.props.detail_strength
    for on in (True, False):
        s.props.detail_strength = strength if on else 0.0
        picture, _ = render(s.scene, OUT / f"closeup_{int(on)}.png", 4 * s.samples, denoise=False)
        lums[on] = picture @ np.array([0.2126, 0.7152, 0.0722])
    s.props.detail_strength, s.props.atmosphere, s.props.clouds = strength, air, clouds
    s.props.ground_detail = ground_detail
    origins, dirs = pixel_rays(s.scene, s.cam)
    points, hit, _ = sphere_hits(origins, dirs, R + s.sea)
    _, land, _ = surface_classes(points, hit, s.planet, s.sea)
    inner = land[1:-1, 1:-1]
    on, off = (float(laplacian(lums[k])[inner].mean()) for k in (True, False))
    return {"detail_ratio": round(on / off, 3), "closeup_land_pixels": int(inner.sum())}


def measure_erosion(s: Session) -> dict:
    from benchmarks import terrain_stats

    return {k: round(v, 3) for k, v in terrain_stats.erosion_slope_ratios(s.planet).items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=240)
    parser.add_argument("--samples", type=int, default=16)
    parser.add_argument("--parts", nargs="+", choices=PARTS, default=PARTS)
    args = parser.parse_args()

    blender_session.start(USER_DIR)
    import bpy

    OUT.mkdir(parents=True, exist_ok=True)
    session = Session(args.size, args.samples)
    results: dict = {}
    for part in args.parts:
        t0 = time.perf_counter()
        results.update(globals()[f"measure_{part}"](session))
        print(f"{part}: {time.perf_counter() - t0:.1f} s", flush=True)
    results["machine"] = f"Cycles CPU, {args.size} px, {args.samples} samples"
    results["bpy"] = bpy.app.version_string
    print(json.dumps(results))


if __name__ == "__main__":
    main()

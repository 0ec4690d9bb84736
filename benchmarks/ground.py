"""The fall from orbit to the ground, measured: a fly-in made by Add Fly-in Camera on the Ground world
preset (radius 200 km, voxel 1 m) with Add's own sun, ending 2 m above low land with a view of far
high ground (as Toward Relief faces), the sun turned to stand 35 degrees up behind the camera,
rendered (Cycles, small frames) at heights falling geometrically from three radii.

- sky_top_blue_ratio, sky_top_luminance: mean blue ÷ red, and mean display luminance (0-1), of the
  top fifth of the 2 m frame.
- aerial_contrast_ratio: luminance spread (standard deviation) of terrain pixels in the farthest
  third of the 2 m frame's terrain (by distance along the pixel's ray) ÷ the nearest third;
  aerial_blue_shift: blue ÷ red of the far third minus that of the near third.
- pop_mean_abs: per height, the frame rendered with its own LOD against the same camera with the
  next frame's LOD, mean |difference| over land pixels, 0-255 (the worst height is reported). The
  fly-in has --fly-frames frames (a few seconds of animation); --frames of them, evenly spaced, so
  at heights falling geometrically, are rendered.
- sun_disc_ratio: from the 2 m eye turned to the sun (35 degrees up), the disc's display luminance ÷
  the sky's around it; low_sun_warmth: red ÷ blue of the sky's lowest sixth seen facing the sun's
  bearing (2 degrees up), with the sun 5 degrees up ÷ with it 35 degrees up.
- cloud_base_over_sky, cloud_base_spread, cloud_sky_clear_share: from the 2 m eye looking 15 degrees
  up, with Cloud Coverage 0.7 (so clouds are in view wherever the fall ends), the pixels the clouds
  change (against a render without them): their mean luminance ÷ the clear sky's, their spread ÷
  their mean, and the share of the sky left clear.
- ground_detail_ratio: high-frequency energy (the squared Laplacian of luminance) of the 2 m frame's
  terrain pixels with Ground Detail on ÷ off.
- frame_build_s_ground: the 2 m frame's LOD build (render detail, from the camera alone), cold: a
  fresh generator, stream and no disk cache.

Usage: .venv-5.3/bin/python benchmarks/ground.py [--frames 8] [--fly-frames 120] [--size 160] [--samples 16]
Writes out/ground/frame_*.png, out/ground/fly_in.png (the frames side by side) and
out/ground/ground_detail.png (the 2 m frame with Ground Detail and without); last line: JSON.
"""

from __future__ import annotations

import argparse
import importlib
import json
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from tools import blender_session  # noqa: E402
from tools.look_measures import laplacian, pixel_rays, render  # noqa: E402

OUT = ROOT / "out" / "ground"
LUMA = np.array([0.2126, 0.7152, 0.0722])
SUN_ELEVATION_DEG = 35.0
SUN_BEHIND_DEG = 50.0  # the sun's bearing off straight behind the camera
LOW_SUN_DEG = 5.0  # the low sun, for the warmth measure
CLOUD_VIEW_PITCH_DEG = 15.0  # the cloud view: clouds from about 6 to 40 km away
CLOUD_VIEW_COVERAGE = 0.7  # the cloud view's cover: clouds in view wherever the fall ends
CLOUD_PIXEL_CHANGE = 0.03  # display luminance by which a pixel the clouds cover differs from clear sky
LANDING_CANDIDATES = 400
LANDING_LEVEL = 6  # the candidates' ground, on 64-voxel chunks: land or sea, roughly how high
FAR_ENOUGH_M = 8000.0  # relief this far away or farther is as good as any: then the highest view wins


def mod(ext, name):
    return importlib.import_module(f"{ext.__name__}.{name}")


def landing_point(ext, obj) -> np.ndarray:
    """A point on low land (above the sea) with a view of distant high ground: points spread evenly
    over the sphere, those on low land scanned for relief as Add Fly-in Camera's Toward Relief does,
    the one whose relief shows farthest away and highest taken (planet space)."""
    fly_in = mod(ext, "operators.fly_in_camera").PLANET_OT_fly_in_camera
    planet, _ = obj.planet.to_settings(render=True)
    sea = planet.radius + obj.planet.ocean_level
    i = np.arange(LANDING_CANDIDATES) + 0.5
    z = 1.0 - 2.0 * i / LANDING_CANDIDATES
    phi = np.pi * (1.0 + 5.0**0.5) * i  # a Fibonacci sphere
    ups = np.stack([np.sqrt(1 - z * z) * np.cos(phi), np.sqrt(1 - z * z) * np.sin(phi), z], axis=1)
    grounds = fly_in._grounds(list(ups), planet, LANDING_LEVEL)
    best, best_score = None, (-1.0, -1.0)
    for up, ground in zip(ups, grounds):
        if ground is None or not sea + 20.0 < ground < sea + 400.0:
            continue
        _, distance, angle = fly_in.relief(up, ground, 2.0, planet, sea)
        score = (min(distance, FAR_ENOUGH_M), angle)
        if score > best_score:
            best, best_score = up, score
    if best is None:
        raise SystemExit("no low land found: change the preset's seed")
    return best * planet.radius


def light_from_behind(obj, cam, sun, elevation_deg: float = SUN_ELEVATION_DEG):
    """Stand the sun `elevation_deg` up at the end of the fall, behind the camera and to its side, so
    the ground ahead is lit and the sky ahead is the blue opposite the sun; returns the unit vector
    toward the sun."""
    from mathutils import Matrix, Vector

    up = (cam.matrix_world.translation - obj.matrix_world.translation).normalized()
    forward = cam.matrix_world.to_quaternion() @ Vector((0.0, 0.0, -1.0))
    across = (forward - up * forward.dot(up)).normalized()
    bearing = Matrix.Rotation(math.radians(SUN_BEHIND_DEG), 3, up) @ -across
    el = math.radians(elevation_deg)
    to_sun = math.sin(el) * up + math.cos(el) * bearing
    sun.rotation_euler = (-to_sun).to_track_quat("-Z", "Y").to_euler()
    return to_sun


def sun_measures(ext, obj, scene, cam, sun, samples: int) -> dict:
    """From the 2 m eye: the sun's disc against the sky (a camera turned to the sun 35 degrees up), and
    the low sun's warmth: the red ÷ blue of the sky between the horizon and the sun, seen by a camera
    facing the sun's bearing, with the sun LOW_SUN_DEG up ÷ with it 35 degrees up."""
    import bpy
    from mathutils import Matrix, Vector

    refresh = mod(ext, "scene.refresh").refresh_planet
    eye = cam.matrix_world.translation.copy()
    up = (eye - obj.matrix_world.translation).normalized()
    view = bpy.data.objects.new("Sun View", cam.data)
    scene.collection.objects.link(view)
    scene.camera = view

    def look(forward: Vector, name: str) -> np.ndarray:
        right = forward.cross(up).normalized()
        rotation = Matrix((right, right.cross(forward), -forward)).transposed().to_quaternion()
        view.matrix_world = Matrix.LocRotScale(eye, rotation, None)
        refresh(obj, scene, deterministic=True, render=True)
        return render_without_rebuild(ext, scene, OUT / f"{name}.png", samples, denoise=True)

    try:
        to_sun = light_from_behind(obj, cam, sun)
        seen = look(to_sun, "sun_view")
        h, w, _ = seen.shape
        lum = seen @ LUMA
        disc = float(lum[h // 2 - 2:h // 2 + 3, w // 2 - 2:w // 2 + 3].max())
        around = np.ones((h, w), bool)
        around[h // 2 - 4:h // 2 + 5, w // 2 - 4:w // 2 + 5] = False
        bearing = (to_sun - up * to_sun.dot(up)).normalized()
        ahead = (math.cos(math.radians(2.0)) * bearing + math.sin(math.radians(2.0)) * up).normalized()
        warm = {}
        for elevation in (LOW_SUN_DEG, SUN_ELEVATION_DEG):
            light_from_behind(obj, cam, sun, elevation)  # on the bearing the view faces
            frame = look(ahead, f"sun_bearing_{elevation:g}")
            sky = ~np.isfinite(terrain_depth(scene, view, obj.planet.uid)) & (frame @ LUMA < 0.98)
            rows = np.nonzero(sky.any(axis=1))[0]
            low_sky = sky & (np.arange(h)[:, None] >= rows.max() - h // 6)  # the sky's lowest sixth of the frame
            warm[elevation] = float(frame[..., 0][low_sky].mean() / max(frame[..., 2][low_sky].mean(), 1e-6))
    finally:
        scene.camera = cam
        bpy.data.objects.remove(view)
        light_from_behind(obj, cam, sun)
    return {"sun_disc_ratio": disc / max(float(lum[around].mean()), 1e-6),
            "low_sun_warmth": warm[LOW_SUN_DEG] / max(warm[SUN_ELEVATION_DEG], 1e-6)}


def cloud_measures(ext, obj, scene, cam, samples: int) -> dict:
    """From the 2 m eye looking CLOUD_VIEW_PITCH_DEG up along the fall's heading, by day: the clouds'
    bases against the clear sky between them (pixels the clouds change, from a render without them):
    their mean luminance ÷ the clear sky's (lit, not a dark sheet), their spread ÷ their mean (relief,
    not a flat sheet) and the share of the sky they leave clear."""
    import bpy
    from mathutils import Matrix, Vector

    eye = cam.matrix_world.translation.copy()
    up = (eye - obj.matrix_world.translation).normalized()
    forward = cam.matrix_world.to_quaternion() @ Vector((0.0, 0.0, -1.0))
    across = (forward - up * forward.dot(up)).normalized()
    pitch = math.radians(CLOUD_VIEW_PITCH_DEG)
    ahead = math.cos(pitch) * across + math.sin(pitch) * up
    right = ahead.cross(up).normalized()
    view = bpy.data.objects.new("Cloud View", cam.data)
    scene.collection.objects.link(view)
    view.matrix_world = Matrix.LocRotScale(eye, Matrix((right, right.cross(ahead), -ahead)).transposed()
                                           .to_quaternion(), None)
    coverage = obj.planet.cloud_coverage
    obj.planet.cloud_coverage = CLOUD_VIEW_COVERAGE
    clouds = obj.planet.clouds_object
    scene.camera = view
    try:
        mod(ext, "scene.refresh").refresh_planet(obj, scene, deterministic=True, render=True)
        seen = render_without_rebuild(ext, scene, OUT / "cloud_view.png", samples, denoise=True)
        clouds.hide_render = True
        clear = render_without_rebuild(ext, scene, OUT / "cloud_view_clear.png", samples, denoise=True)
        sky = ~np.isfinite(terrain_depth(scene, view, obj.planet.uid))
    finally:
        clouds.hide_render = False
        obj.planet.cloud_coverage = coverage
        scene.camera = cam
        bpy.data.objects.remove(view)
    lum, clear_lum = seen @ LUMA, clear @ LUMA
    cloud = sky & (np.abs(lum - clear_lum) > CLOUD_PIXEL_CHANGE)
    gap = sky & ~cloud
    if cloud.sum() < 9 or gap.sum() < 9:
        return {"cloud_base_over_sky": None, "cloud_base_spread": None, "cloud_sky_clear_share": float(gap.mean())}
    return {"cloud_base_over_sky": float(lum[cloud].mean() / max(lum[gap].mean(), 1e-6)),
            "cloud_base_spread": float(lum[cloud].std() / max(lum[cloud].mean(), 1e-6)),
            "cloud_sky_clear_share": float(gap.sum() / sky.sum())}


def terrain_depth(scene, cam, uid) -> np.ndarray:
    """Distance along each pixel's ray to the planet's terrain (inf where the ray meets none)."""
    import bpy
    from mathutils import Vector

    depsgraph = bpy.context.evaluated_depsgraph_get()
    origins, dirs = pixel_rays(scene, cam)
    h, w, _ = dirs.shape
    out = np.full((h, w), np.inf)
    for y in range(h):
        for x in range(w):
            start, d = Vector(origins[y, x]), Vector(dirs[y, x])
            travelled = 0.0
            for _ in range(6):  # through the shells (air, clouds, sea)
                hit, location, _, _, hit_obj, _ = scene.ray_cast(depsgraph, start, d)
                if not hit:
                    break
                step = (location - start).length
                travelled += step
                if hit_obj.get("voxel_planet_uid") == uid:
                    out[y, x] = travelled
                    break
                start = location + d * 1e-2
                travelled += 1e-2
    return out


def build_for(ext, obj, scene, frame: int) -> float:
    """Set `frame` without building, then build its LOD as a render would; the seconds it took."""
    with mod(ext, "scene.handlers").suspended():
        scene.frame_set(frame)
    return mod(ext, "scene.refresh").refresh_planet(obj, scene, deterministic=True, render=True).seconds


def render_without_rebuild(ext, scene, path, samples, denoise=False):
    """Render the camera where it is with the chunks shown now (the render_pre build left out)."""
    import bpy

    handlers = mod(ext, "scene.handlers")
    planets = [o for o in scene.objects if o.planet.is_planet]
    mod(ext, "scene.pixel_footprint").apply_pixel_angle(scene, planets)  # what render_pre does besides the build
    bpy.app.handlers.render_pre.remove(handlers.on_render_pre)
    try:
        with handlers.suspended():  # a render re-evaluates its frame, which would build for it
            return render(scene, path, samples, denoise=denoise)[0]
    finally:
        bpy.app.handlers.render_pre.append(handlers.on_render_pre)


def save_strip(bpy, pictures, path) -> None:
    """Pictures (H, W, 3, display values, top row first) side by side, as a PNG."""
    strip = np.concatenate(pictures, axis=1)
    image = bpy.data.images.new(path.stem, strip.shape[1], strip.shape[0])
    image.pixels = np.concatenate([strip[::-1], np.ones(strip.shape[:2] + (1,))], axis=2).ravel()
    image.filepath_raw = str(path)
    image.file_format = "PNG"
    image.save()
    bpy.data.images.remove(image)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=8, help="heights rendered, from three radii down to 2 m")
    parser.add_argument("--fly-frames", type=int, default=120, help="frames of the fly-in")
    parser.add_argument("--size", type=int, default=160)
    parser.add_argument("--samples", type=int, default=16)
    args = parser.parse_args()
    ext, _ = blender_session.start(ROOT / "out" / "ground-user")
    import bpy
    from mathutils import Vector

    OUT.mkdir(parents=True, exist_ok=True)
    bpy.ops.wm.read_homefile(use_factory_startup=True)
    scene = bpy.context.scene
    for o in [o for o in scene.objects if o.type == "MESH"]:
        bpy.data.objects.remove(o)  # the factory cube
    assert bpy.ops.planet.add(generate=False) == {"FINISHED"}
    obj = bpy.context.active_object
    preset = mod(ext, "operators.planet_presets").preset_path("Ground world")
    assert bpy.ops.script.execute_preset(filepath=str(preset), menu_idname="PLANET_MT_presets") == {"FINISHED"}
    sun = next(o for o in scene.objects if o.type == "LIGHT" and o.data.type == "SUN")
    scene.cursor.location = obj.matrix_world @ Vector(landing_point(ext, obj))
    scene.frame_start, scene.frame_end = 1, args.fly_frames
    shown = [round(1 + i * (args.fly_frames - 1) / (args.frames - 1)) for i in range(args.frames)]
    assert bpy.ops.planet.fly_in_camera(new_camera=True, start_altitude=3.0, end_height=2.0,
                                        end_pitch=math.radians(2.0)) == {"FINISHED"}
    cam = scene.camera
    with mod(ext, "scene.handlers").suspended():  # no LOD build: the camera's place is all it needs
        scene.frame_set(args.fly_frames)
    light_from_behind(obj, cam, sun)
    scene.render.engine = "CYCLES"
    scene.render.resolution_x, scene.render.resolution_y = args.size, args.size * 9 // 16
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = "PNG"
    api = mod(ext, "gpu.api")

    # The 2 m frame's build, cold.
    api.stop_shared_workers()
    api.shared_worker()
    bpy.context.view_layer.objects.active = obj
    bpy.ops.planet.clear()
    build_s = build_for(ext, obj, scene, args.fly_frames)
    print(f"2 m frame: LOD build {build_s:.2f} s cold", flush=True)

    frames, pops = {}, []
    for frame in shown:
        build_for(ext, obj, scene, frame)
        height = (cam.matrix_world.translation - obj.matrix_world.translation).length - obj.planet.radius
        own = render_without_rebuild(ext, scene, OUT / f"frame_{frame}.png", args.samples)
        frames[frame] = own
        if frame < args.fly_frames:  # the next frame's LOD, seen from this camera
            build_for(ext, obj, scene, frame + 1)
            with mod(ext, "scene.handlers").suspended():
                scene.frame_set(frame)
            nxt = render_without_rebuild(ext, scene, OUT / f"frame_{frame}_next_lod.png", args.samples)
            land = np.isfinite(terrain_depth(scene, cam, obj.planet.uid))
            pop = float(np.abs(own - nxt)[land].mean() * 255) if land.any() else 0.0
            pops.append({"frame": frame, "height_m": height, "pop_mean_abs": pop})
            print(f"frame {frame}: {height:,.0f} m up, pop {pop:.2f}", flush=True)

    # The measures read the 2 m frame denoised (the same camera and chunks): render noise is no contrast.
    last = render_without_rebuild(ext, scene, OUT / "frame_measured.png", args.samples, denoise=True)
    top = last[: last.shape[0] // 5]
    sky_blue = float(top[..., 2].mean() / max(top[..., 0].mean(), 1e-6))
    sky_lum = float((top @ LUMA).mean())
    depth = terrain_depth(scene, cam, obj.planet.uid)
    land = np.isfinite(depth)
    far_ratio = blue_shift = None
    if land.sum() >= 9:
        d = depth[land]
        near_cut, far_cut = np.quantile(d, [1 / 3, 2 / 3])
        lum = last @ LUMA
        near, far = land & (depth <= near_cut), land & (depth >= far_cut)
        far_ratio = float(lum[far].std() / max(lum[near].std(), 1e-6))
        bluer = last[..., 2] / np.maximum(last[..., 0], 1e-6)
        blue_shift = float(bluer[far].mean() - bluer[near].mean())
    # Ground detail: the high-frequency energy (squared Laplacian) of the terrain, on ÷ off.
    detail = obj.planet.ground_detail
    obj.planet.ground_detail = 0.0
    plain = render_without_rebuild(ext, scene, OUT / "frame_no_ground_detail.png", args.samples, denoise=True)
    obj.planet.ground_detail = detail
    inner = land[1:-1, 1:-1]
    detail_ratio = float((laplacian(last @ LUMA)[inner] ** 2).mean()
                         / max((laplacian(plain @ LUMA)[inner] ** 2).mean(), 1e-12))
    sun = sun_measures(ext, obj, scene, cam, sun, args.samples)
    sun.update(cloud_measures(ext, obj, scene, cam, args.samples))
    save_strip(bpy, [frames[f] for f in sorted(frames)], OUT / "fly_in.png")
    save_strip(bpy, [last, plain], OUT / "ground_detail.png")  # the 2 m frame with Ground Detail, without
    result = {"device": api.backend_status(), "frames": shown, "size": args.size, "samples": args.samples,
              "sky_top_blue_ratio": sky_blue, "sky_top_luminance": sky_lum,
              "aerial_contrast_ratio": far_ratio, "aerial_blue_shift": blue_shift,
              "pop_mean_abs": max((p["pop_mean_abs"] for p in pops), default=0.0), "pops": pops,
              "ground_detail_ratio": detail_ratio, "frame_build_s_ground": build_s,
              "terrain_pixels": int(land.sum()), **sun}
    print(f"2 m frame: ground detail {detail_ratio:.2f} times the high frequencies; sky blue/red {sky_blue:.2f}, "
          f"luminance {sky_lum:.3f}; aerial contrast {far_ratio}, blue shift {blue_shift}; sun disc "
          f"{sun['sun_disc_ratio']:.2f} times the sky, low sun {sun['low_sun_warmth']:.2f} times as red; "
          f"cloud bases {sun['cloud_base_over_sky']} of the sky, "
          f"spread {sun['cloud_base_spread']}", flush=True)
    print(json.dumps(result))


if __name__ == "__main__":
    main()

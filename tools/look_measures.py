"""Measuring what a render shows: the ray through each pixel, where it meets the planet, and renders
of one named value of the planet's surface material (its snow mask, say) in place of its shading.
benchmarks/looks.py and the look tests share these."""

from __future__ import annotations

import time

import numpy as np

SUN_FROM_VIEW_DEG = 75.0  # the tools' pictures light the planet from this far off the view direction


def render(scene, path, samples: int, denoise: bool = True) -> tuple[np.ndarray, float]:
    """Render the scene's camera; (H, W, 3) display values in [0, 1] top row first, and seconds."""
    import bpy

    scene.cycles.samples = samples
    scene.cycles.use_denoising = denoise
    scene.render.filepath = str(path)
    t0 = time.perf_counter()
    bpy.ops.render.render(write_still=True)
    seconds = time.perf_counter() - t0
    image = bpy.data.images.load(scene.render.filepath, check_existing=False)
    w, h = image.size
    pixels = np.array(image.pixels[:], dtype=np.float32).reshape(h, w, 4)[::-1, :, :3]
    bpy.data.images.remove(image)
    return pixels, seconds


def pixel_rays(scene, cam) -> tuple[np.ndarray, np.ndarray]:
    """World-space origin and unit direction of the ray through each pixel's centre, (H, W, 3)."""
    w, h = scene.render.resolution_x, scene.render.resolution_y
    frame = [cam.matrix_world.to_3x3() @ v for v in cam.data.view_frame(scene=scene)]
    # view_frame: top-right, bottom-right, bottom-left, top-left (camera space, at the focal plane)
    tr, br, bl, tl = (np.array(v) for v in frame)
    u = (np.arange(w) + 0.5) / w
    v = (np.arange(h) + 0.5) / h
    top = tl[None, :] + (tr - tl)[None, :] * u[:, None]
    bottom = bl[None, :] + (br - bl)[None, :] * u[:, None]
    dirs = top[None, :, :] + (bottom - top)[None, :, :] * v[:, None, None]
    dirs /= np.linalg.norm(dirs, axis=-1, keepdims=True)
    return np.broadcast_to(np.array(cam.matrix_world.translation), dirs.shape), dirs


def sphere_hits(origins, dirs, radius: float):
    """Nearest hit of each ray with a sphere at the origin: (points, hit mask, closest distance)."""
    b = np.einsum("...i,...i->...", origins, dirs)
    c = np.einsum("...i,...i->...", origins, origins) - radius * radius
    disc = b * b - c
    t = -b - np.sqrt(np.maximum(disc, 0.0))
    closest = np.sqrt(np.maximum(np.einsum("...i,...i->...", origins, origins) - b * b, 0.0))
    return origins + dirs * t[..., None], disc > 0, closest


def surface_classes(points, hit, planet, sea_level: float):
    """Per pixel: latitude (radians), land mask and height (share of the terrain's reach) of the ground
    under each hit point, from the density field along the radial line."""
    from benchmarks import terrain_stats

    lat = np.zeros(hit.shape)
    land = np.zeros(hit.shape, bool)
    height = np.zeros(hit.shape)
    p = points[hit]
    directions = p / np.linalg.norm(p, axis=-1, keepdims=True)
    radii = terrain_stats.surface_radii(planet, directions)
    lat[hit] = np.arcsin(np.clip(directions[:, 2], -1, 1))
    land[hit] = radii > planet.radius + sea_level
    height[hit] = (radii - planet.radius) / planet.noise.elevation_bound
    return lat, land, height


def value_render(scene, material, node_name: str, path, hide=()) -> np.ndarray:
    """Render the value of one named node of a material as its emission, with the `hide` objects
    hidden; returns (H, W) linear values (the Standard view's sRGB encoding undone)."""
    import bpy

    tree = material.node_tree
    output = next(n for n in tree.nodes if n.type == "OUTPUT_MATERIAL" and n.is_active_output)
    old = output.inputs["Surface"].links[0].from_socket
    emission = tree.nodes.new("ShaderNodeEmission")
    tree.links.new(tree.nodes[node_name].outputs[0], emission.inputs["Color"])
    tree.links.new(emission.outputs[0], output.inputs["Surface"])
    view = scene.view_settings.view_transform
    scene.view_settings.view_transform = "Standard"
    for o in hide:
        o.hide_render = True
    try:
        pixels, _ = render(scene, path, 4, denoise=False)
    finally:
        for o in hide:
            o.hide_render = False
        scene.view_settings.view_transform = view
        tree.links.new(old, output.inputs["Surface"])
        tree.nodes.remove(emission)
        bpy.context.view_layer.update()
    v = pixels[..., 0].astype(np.float64)
    return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)


def mask_render(scene, planet_obj, node_name: str, path) -> np.ndarray:
    """value_render of the surface material, with the ocean, air and clouds hidden."""
    props = planet_obj.planet
    shells = [o for o in (props.ocean_object, props.atmosphere_object, props.clouds_object) if o is not None]
    return value_render(scene, props.surface_material, node_name, path, hide=shells)


def aim(scene, cam, eye, target=(0.0, 0.0, 0.0), lens: float = 36.0):
    import bpy
    from mathutils import Vector

    from tools import render_scene

    cam.location = Vector(eye)
    cam.rotation_euler = (Vector(target) - cam.location).to_track_quat("-Z", "Y").to_euler()
    cam.data.lens = lens
    sun = scene.objects["Sun"]
    sun.rotation_euler = render_scene.sun_from(Vector(eye) - Vector(target), SUN_FROM_VIEW_DEG, 20.0)
    bpy.context.view_layer.update()  # the matrices the pixel rays are made from


def laplacian(lum: np.ndarray) -> np.ndarray:
    return np.abs(4 * lum[1:-1, 1:-1] - lum[:-2, 1:-1] - lum[2:, 1:-1] - lum[1:-1, :-2] - lum[1:-1, 2:])

"""The angle one pixel of a render spans, for the surface material's fades of detail finer than a
pixel (material/ground_detail.py): set before each render from its camera and resolution, so a small
preview does not shimmer where a large frame shows the detail."""

from __future__ import annotations

from ..material.ground_detail import PIXEL_ANGLE


def render_pixel_angle(scene) -> float | None:
    """Radians per pixel of the scene camera's render (perspective cameras; None otherwise)."""
    cam = scene.camera
    if cam is None or cam.type != "CAMERA" or cam.data.type != "PERSP":
        return None
    render = scene.render
    scale = render.resolution_percentage / 100.0
    pixels = max(render.resolution_x * render.pixel_aspect_x, render.resolution_y * render.pixel_aspect_y) * scale
    return cam.data.angle / max(pixels, 1.0)  # the angle spans the larger side (sensor fit Auto)


def apply_pixel_angle(scene, planets) -> None:
    """Give the surface materials of `planets` the render's pixel angle (left alone where unknown)."""
    angle = render_pixel_angle(scene)
    if angle is None:
        return
    for obj in planets:
        mat = obj.planet.surface_material
        node = mat.node_tree.nodes.get(PIXEL_ANGLE) if mat is not None else None
        if node is not None and abs(node.outputs[0].default_value - angle) > 1e-9:
            node.outputs[0].default_value = angle

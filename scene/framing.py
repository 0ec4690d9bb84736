"""Framing a new planet: the 3D view and the scene camera moved or widened so the artist sees it.

Planets are kilometres across while Blender's factory scene is a few metres: its camera sits inside a
default planet and clips at 100 m, its view at 1,000 m. Framing works like *Frame Selected*: the view
(or camera) looks at the planet's centre from far enough that the whole sphere fits, and its clip
range reaches past the far side."""

from __future__ import annotations

import math

from mathutils import Vector

MARGIN = 1.15  # the sphere's silhouette fills about 87 % of the frame's shorter side
CLIP_START_FRACTION = 1e-3  # of the distance to the surface: near enough, with depth precision left


def fit_distance(radius: float, half_angle: float) -> float:
    """Distance from a sphere's centre at which it fills a cone of `half_angle` (radians), with MARGIN."""
    return MARGIN * radius / math.sin(max(half_angle, 1e-3))


def frame_camera(camera, centre: Vector, radius: float, aspect: float) -> bool:
    """Move the camera back along its line to the planet, aim it at the centre and extend its clip
    range, when it is inside the planet or cannot see all of it. Returns whether it changed.

    aspect: the render's width / height (the camera's angle is of its wider side with AUTO fit)."""
    data = camera.data
    if data.type != "PERSP":
        data.type = "PERSP"
    half_wide = data.angle / 2
    half_narrow = math.atan(math.tan(half_wide) / max(aspect, 1 / aspect))
    eye = camera.matrix_world.translation
    offset = eye - centre
    distance = offset.length
    look = -(camera.matrix_world.to_quaternion() @ Vector((0.0, 0.0, 1.0)))
    sees = distance > radius and look.angle(-offset, math.pi) + math.asin(min(1.0, radius / distance)) < half_narrow
    if sees and data.clip_end >= distance + radius and data.clip_start < distance - radius:
        return False
    if not sees:
        direction = offset.normalized() if distance > 1e-6 * radius else Vector((1.0, -1.0, 0.6)).normalized()
        distance = fit_distance(radius, half_narrow)
        camera.matrix_world = _looking_at(centre + direction * distance, centre, camera.matrix_world)
    data.clip_end = max(data.clip_end, 2.0 * (distance + radius))
    data.clip_start = min(data.clip_start, CLIP_START_FRACTION * (distance - radius))
    return True


def frame_view(space, region_3d, centre: Vector, radius: float) -> None:
    """Aim the 3D view at the planet from where the whole sphere fits, and clip past its far side."""
    half_angle = 2 * math.atan(36.0 / (2 * space.lens)) / 2  # the view's lens over a 36 mm sensor
    region_3d.view_location = centre
    region_3d.view_distance = fit_distance(radius, half_angle)
    space.clip_end = max(space.clip_end, 2.0 * (region_3d.view_distance + radius))
    space.clip_start = min(space.clip_start, CLIP_START_FRACTION * (region_3d.view_distance - radius))


def _looking_at(eye: Vector, target: Vector, old_matrix):
    """A world matrix at `eye` looking at `target` (camera -Z forward, Y up), keeping the old scale."""
    rotation = (target - eye).to_track_quat("-Z", "Y")
    scale = old_matrix.to_scale()
    from mathutils import Matrix

    return Matrix.LocRotScale(eye, rotation, scale)

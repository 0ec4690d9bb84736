"""Where the viewer is, in a planet's own space (the planet Empty's local frame)."""

from __future__ import annotations


def viewer_position(planet_obj, scene, depsgraph=None) -> tuple[float, float, float]:
    """The scene camera in planet space; with no camera, a point three radii above the north pole, so
    the coarse levels show the whole planet.

    depsgraph: read the camera and planet as that depsgraph evaluated them. During an animation
    render only the render depsgraph has them at the frame being rendered; the original objects
    still hold the viewport's frame.
    """
    camera = scene.camera
    if camera is None:
        return (0.0, 0.0, 3.0 * float(planet_obj.planet.radius))
    if depsgraph is not None:
        camera = camera.evaluated_get(depsgraph)
        planet_obj = planet_obj.evaluated_get(depsgraph)
    return _to_planet(planet_obj, camera.matrix_world.translation)


def viewport_position(planet_obj, window_manager) -> tuple[float, float, float] | None:
    """The active 3D viewport's eye in planet space, or None without a viewport (background mode).
    Orbiting the viewport changes no scene data, so live mode polls this every tick."""
    for window in getattr(window_manager, "windows", ()):
        for area in window.screen.areas:
            if area.type == "VIEW_3D":
                region_3d = area.spaces.active.region_3d
                return _to_planet(planet_obj, region_3d.view_matrix.inverted().translation)
    return None


def live_viewer(planet_obj, scene, window_manager) -> tuple[float, float, float]:
    if planet_obj.planet.viewer == "VIEWPORT":
        eye = viewport_position(planet_obj, window_manager)
        if eye is not None:
            return eye
    return viewer_position(planet_obj, scene)


def _to_planet(planet_obj, world_point) -> tuple[float, float, float]:
    local = planet_obj.matrix_world.inverted() @ world_point
    return (float(local.x), float(local.y), float(local.z))

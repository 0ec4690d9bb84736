"""Where the viewer is, in a planet's own space (the planet Empty's local frame)."""

from __future__ import annotations


def viewer_position(planet_obj, scene) -> tuple[float, float, float]:
    """The scene camera in planet space; with no camera, a point three radii above the north pole, so
    the coarse levels show the whole planet."""
    camera = scene.camera
    if camera is None:
        return (0.0, 0.0, 3.0 * float(planet_obj.planet.radius))
    local = planet_obj.matrix_world.inverted() @ camera.matrix_world.translation
    return (float(local.x), float(local.y), float(local.z))

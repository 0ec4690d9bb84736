"""The sun's disc in the sky. Cycles never shows a sun lamp to the camera, so a sky seen from the ground
has no sun in it; the space world gets one: an emission as wide as the lamp's angle, in the direction
it shines from, as bright as its energy spread over the disc (irradiance over solid angle), seen by
camera rays only (the lamp already lights the scene). Behind the air it is dimmed and reddened by the
air's own volume, so a low sun turns orange with no colour set anywhere. Drivers tie it to the lamp:
turn or dim the sun and the disc follows, on a farm too (no Python expressions, so no trust needed)."""

from __future__ import annotations

import math

from ..material.node_builder import NodeBuilder

DISC = "Sun Disc"  # the frame holding the disc's nodes; its presence marks a world that has one
ROTATION, ANGLE, ENERGY = "Sun Rotation", "Sun Angle", "Sun Energy"
EDGE_SOFTNESS = 0.1  # share of the disc's radius over which its edge fades (no aliased rim)


def has_sun_disc(world) -> bool:
    return world is not None and world.node_tree is not None and DISC in world.node_tree.nodes


def add_sun_disc(world, sun) -> bool:
    """Add the disc of `sun` (a sun lamp object) to `world`'s background; returns whether it did (a
    world that has one already, or has no Background node into its output, is left alone)."""
    tree = world.node_tree
    if has_sun_disc(world):
        return False
    output = next((n for n in tree.nodes if n.bl_idname == "ShaderNodeOutputWorld" and n.is_active_output), None)
    if output is None or not output.inputs["Surface"].links:
        return False
    background = output.inputs["Surface"].links[0].from_socket
    frame = tree.nodes.new("NodeFrame")
    frame.name = frame.label = DISC
    nb = NodeBuilder(tree, frame)
    # The direction the light comes from: the lamp's +Z, turned by its world rotation.
    turn = nb.node("ShaderNodeVectorRotate", ROTATION, rotation_type="EULER_XYZ")
    turn.inputs["Vector"].default_value = (0.0, 0.0, 1.0)
    for axis in range(3):
        _drive(turn.inputs["Rotation"], axis, sun, f"ROT_{'XYZ'[axis]}")
    angle = nb.value(ANGLE, sun.data.angle)
    _drive_property(angle.node.outputs[0], sun.data, "angle")
    energy = nb.value(ENERGY, sun.data.energy)
    _drive_property(energy.node.outputs[0], sun.data, "energy")
    view = nb.vector_math("NORMALIZE", nb.node("ShaderNodeTexCoord").outputs["Generated"])  # the ray's direction
    cosine = nb.vector_math("DOT_PRODUCT", view, turn.outputs[0])
    radius = nb.math("MULTIPLY", angle, 0.5)
    inner = nb.math("COSINE", nb.math("MULTIPLY", radius, 1.0 - EDGE_SOFTNESS))
    outer = nb.math("COSINE", nb.math("MULTIPLY", radius, 1.0 + EDGE_SOFTNESS))
    disc = nb.map_range(cosine, outer, inner, smooth=True)
    # Radiance: the lamp's irradiance over the disc's solid angle, pi r^2 (small angles).
    solid_angle = nb.math("MULTIPLY", nb.math("MULTIPLY", radius, radius), math.pi)
    radiance = nb.math("DIVIDE", energy, nb.math("MAXIMUM", solid_angle, 1e-9))
    seen = nb.math("MULTIPLY", disc, nb.node("ShaderNodeLightPath").outputs["Is Camera Ray"])
    emission = nb.node("ShaderNodeEmission")
    emission.inputs["Color"].default_value = tuple(sun.data.color) + (1.0,)
    nb.feed(emission.inputs["Strength"], nb.math("MULTIPLY", seen, radiance))
    both = nb.node("ShaderNodeAddShader")
    tree.links.new(background, both.inputs[0])
    tree.links.new(emission.outputs[0], both.inputs[1])
    tree.links.new(both.outputs[0], output.inputs["Surface"])
    return True


def _drive(socket, index: int, obj, transform: str) -> None:
    """Drive one component of `socket` by a world-space rotation channel of `obj`."""
    fcurve = socket.driver_add("default_value", index)
    driver = fcurve.driver
    driver.type = "SUM"  # no Python expression: runs without Auto Run
    var = driver.variables.new()
    var.type = "TRANSFORMS"
    target = var.targets[0]
    target.id = obj
    target.transform_type = transform
    target.transform_space = "WORLD_SPACE"
    target.rotation_mode = "XYZ"


def _drive_property(socket, data, path: str) -> None:
    """Drive `socket`'s value by `data`'s property `path` (a Light's angle or energy)."""
    driver = socket.driver_add("default_value").driver
    driver.type = "SUM"
    var = driver.variables.new()
    var.type = "SINGLE_PROP"
    target = var.targets[0]
    target.id_type = "LIGHT"
    target.id = data
    target.data_path = path

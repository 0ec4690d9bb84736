"""Per-planet materials: the surface reads the vertex attributes `height` (0 at sea level, 1 at the
highest the terrain can reach) and `slope` (radians between the normal and radial up) through Map Range
nodes, a color ramp (the gradient) and a blend toward a rock color on steep ground, into a Principled
BSDF; the optional ocean is a glassy water shader. Editing any of it recolors the planet without
regenerating geometry: the attributes are stored on the meshes (so they survive baking and export).
"""

from __future__ import annotations

import bpy

from ..scene.region_objects import UID_PROP

ROLE_PROP = "voxel_planet_material"
GRADIENTS = {  # (position, RGBA) stops for the built-in looks
    "EARTH": ((0.0, (0.55, 0.50, 0.34, 1)), (0.05, (0.10, 0.26, 0.05, 1)), (0.40, (0.24, 0.26, 0.10, 1)),
              (0.70, (0.30, 0.25, 0.21, 1)), (0.95, (0.92, 0.92, 0.95, 1))),
    "MOON": ((0.0, (0.16, 0.16, 0.16, 1)), (0.35, (0.32, 0.32, 0.31, 1)), (0.75, (0.55, 0.55, 0.53, 1)),
             (1.0, (0.75, 0.75, 0.73, 1))),
    "ICE": ((0.0, (0.55, 0.70, 0.85, 1)), (0.2, (0.80, 0.88, 0.95, 1)), (0.6, (0.95, 0.97, 1.0, 1)),
            (1.0, (1.0, 1.0, 1.0, 1))),
    "DESERT": ((0.0, (0.70, 0.45, 0.22, 1)), (0.3, (0.80, 0.58, 0.32, 1)), (0.6, (0.62, 0.33, 0.16, 1)),
               (1.0, (0.45, 0.22, 0.12, 1))),
    "LAVA": ((0.0, (0.90, 0.25, 0.02, 1)), (0.08, (0.12, 0.05, 0.04, 1)), (0.5, (0.07, 0.06, 0.06, 1)),
             (1.0, (0.18, 0.16, 0.15, 1))),
}
HEIGHT_RANGE, GRADIENT, SLOPE_RANGE, ROCK_MIX = "Height Range", "Height Gradient", "Slope Range", "Rock Mix"
DEFAULT_SLOPE_RANGE = (0.55, 0.95)  # radians: where rock starts showing, and where it is all rock


# The planet property that points at each material role.
POINTERS = {"surface": "surface_material", "ocean": "ocean_material"}


def _new_material(planet_obj, role: str, name: str):
    mat = bpy.data.materials.new(f"{planet_obj.name} {name}")
    mat[UID_PROP] = planet_obj.planet.uid  # finds it once the planet is deleted (scene/handlers.py)
    mat[ROLE_PROP] = role
    if not mat.use_nodes:  # always on from Blender 5.0; needed on 4.2-4.5
        mat.use_nodes = True
    setattr(planet_obj.planet, POINTERS[role], mat)
    return mat


def surface_material_if_any(planet_obj):
    """The planet's surface material if it exists (panels must not create data while drawing)."""
    return planet_obj.planet.surface_material


def surface_material(planet_obj) -> bpy.types.Material:
    """The planet's surface material, created on first use."""
    mat = planet_obj.planet.surface_material
    if mat is not None:
        return mat
    mat = _new_material(planet_obj, "surface", "Surface")
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    bsdf = next(n for n in nodes if n.type == "BSDF_PRINCIPLED")
    bsdf.inputs["Roughness"].default_value = 0.85
    height = nodes.new("ShaderNodeAttribute")
    height.attribute_name, height.location = "height", (-1100, 300)
    height_range = nodes.new("ShaderNodeMapRange")
    height_range.name = height_range.label = HEIGHT_RANGE
    height_range.location = (-850, 300)
    height_range.inputs["From Min"].default_value = 0.0  # sea level, as a fraction of the terrain's reach
    height_range.inputs["From Max"].default_value = 1.0  # the height the gradient ends at
    ramp = nodes.new("ShaderNodeValToRGB")
    ramp.name = ramp.label = GRADIENT
    ramp.location = (-600, 300)
    set_gradient(mat, GRADIENTS.get(planet_obj.planet.gradient, GRADIENTS["EARTH"]))
    slope = nodes.new("ShaderNodeAttribute")
    slope.attribute_name, slope.location = "slope", (-1100, 0)
    slope_range = nodes.new("ShaderNodeMapRange")
    slope_range.name = slope_range.label = SLOPE_RANGE
    slope_range.location = (-850, 0)
    # radians: rock starts showing, all rock
    slope_range.inputs["From Min"].default_value, slope_range.inputs["From Max"].default_value = DEFAULT_SLOPE_RANGE
    mix = nodes.new("ShaderNodeMix")
    mix.name = mix.label = ROCK_MIX
    mix.data_type = "RGBA"
    mix.location = (-300, 200)
    mix.inputs[7].default_value = (0.22, 0.20, 0.19, 1.0)  # rock color (B)
    links.new(height.outputs["Fac"], height_range.inputs["Value"])
    links.new(height_range.outputs["Result"], ramp.inputs["Fac"])
    links.new(slope.outputs["Fac"], slope_range.inputs["Value"])
    links.new(slope_range.outputs["Result"], mix.inputs[0])
    links.new(ramp.outputs["Color"], mix.inputs[6])
    links.new(mix.outputs[2], bsdf.inputs["Base Color"])
    return mat


def gradient_node(mat):
    return mat.node_tree.nodes.get(GRADIENT)


def set_gradient(mat, stops) -> None:
    """Replace the color ramp's stops with (position, RGBA) pairs."""
    elements = gradient_node(mat).color_ramp.elements
    while len(elements) > 1:
        elements.remove(elements[-1])
    elements[0].position, elements[0].color = stops[0]
    for position, color in stops[1:]:
        elements.new(position).color = color


def look_of(mat) -> dict:
    """The artist-editable look of a surface material as plain data: the ramp's stops and
    interpolation, the height and slope ranges, the rock color (presets store it)."""
    nodes = mat.node_tree.nodes
    ramp = nodes[GRADIENT].color_ramp
    height, slope = nodes[HEIGHT_RANGE].inputs, nodes[SLOPE_RANGE].inputs
    return {
        "ramp": [[round(e.position, 6), [round(c, 6) for c in e.color]] for e in ramp.elements],
        "interpolation": ramp.interpolation,
        "height_range": [height["From Min"].default_value, height["From Max"].default_value],
        "slope_range": [slope["From Min"].default_value, slope["From Max"].default_value],
        "rock": list(nodes[ROCK_MIX].inputs[7].default_value),
    }


def apply_look(mat, look: dict) -> None:
    """Set what look_of() reads; keys left out stay as they are."""
    nodes = mat.node_tree.nodes
    if "ramp" in look:
        set_gradient(mat, [(float(pos), tuple(color)) for pos, color in look["ramp"]])
    if "interpolation" in look:
        nodes[GRADIENT].color_ramp.interpolation = look["interpolation"]
    for key, node in (("height_range", HEIGHT_RANGE), ("slope_range", SLOPE_RANGE)):
        if key in look:
            nodes[node].inputs["From Min"].default_value, nodes[node].inputs["From Max"].default_value = look[key]
    if "rock" in look:
        nodes[ROCK_MIX].inputs[7].default_value = tuple(look["rock"])


def ocean_material(planet_obj, color=(0.02, 0.10, 0.22, 1.0), emission=0.0) -> bpy.types.Material:
    mat = planet_obj.planet.ocean_material
    if mat is None:
        mat = _new_material(planet_obj, "ocean", "Ocean")
        bsdf = next(n for n in mat.node_tree.nodes if n.type == "BSDF_PRINCIPLED")
        bsdf.inputs["Roughness"].default_value = 0.04
        bsdf.inputs["IOR"].default_value = 1.33
        bsdf.inputs["Transmission Weight"].default_value = 0.85
    bsdf = next(n for n in mat.node_tree.nodes if n.type == "BSDF_PRINCIPLED")
    bsdf.inputs["Base Color"].default_value = color
    bsdf.inputs["Emission Color"].default_value = color
    bsdf.inputs["Emission Strength"].default_value = emission
    return mat

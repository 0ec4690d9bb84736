"""The optional ocean: a sphere at sea level with a water material. The water is mostly see-through
where it is looked at from above (the sea floor below carries the depth's color, material/surface.py)
and turns to a mirror at grazing angles, with a low roughness for the sun's glint; it has no
refraction, so Cycles shows no caustic noise through it."""

from __future__ import annotations

from . import shells
from .node_builder import NodeBuilder, set_if_changed
from .surface import new_material

WATER_BSDF, CLARITY = "Water", "Water Clarity"
DEFAULT_CLARITY = 0.7  # how much of the sea floor shows from straight above


def ocean_object(planet_obj):
    """The planet's ocean sphere (PlanetProperties.ocean_object), or None."""
    return planet_obj.planet.ocean_object


def update_ocean(planet_obj) -> None:
    """Create, resize or remove the ocean to match the planet's settings."""
    props = planet_obj.planet
    if not props.ocean:
        shells.remove_shell(planet_obj, "ocean_object")
        return
    mat = ocean_material(planet_obj, tuple(props.ocean_color), props.ocean_emission)
    shells.ensure_shell(planet_obj, "ocean_object", "Ocean", mat, props.radius + props.ocean_level)


def ocean_material(planet_obj, color=(0.02, 0.10, 0.22, 1.0), emission=0.0):
    mat = planet_obj.planet.ocean_material
    if mat is None:
        mat = new_material(planet_obj, "ocean", "Ocean")
        _build_water(mat.node_tree)
    nodes = mat.node_tree.nodes
    bsdf = nodes.get(WATER_BSDF) or next(n for n in nodes if n.type == "BSDF_PRINCIPLED")
    for key, value in (("Base Color", tuple(color)), ("Emission Color", tuple(color)),
                       ("Emission Strength", emission)):
        set_if_changed(bsdf.inputs[key], value)
    return mat


def _build_water(tree) -> None:
    nb = NodeBuilder(tree)
    bsdf = next(n for n in tree.nodes if n.type == "BSDF_PRINCIPLED")
    bsdf.name = bsdf.label = WATER_BSDF
    bsdf.inputs["Roughness"].default_value = 0.05
    bsdf.inputs["IOR"].default_value = 1.33
    output = next(n for n in tree.nodes if n.type == "OUTPUT_MATERIAL")
    fresnel = nb.node("ShaderNodeLayerWeight")
    fresnel.inputs["Blend"].default_value = 0.1
    clarity = nb.value(CLARITY, DEFAULT_CLARITY)
    opacity = nb.map_range(fresnel.outputs["Fresnel"], 0.0, 1.0, nb.math("SUBTRACT", 1.0, clarity), 1.0)
    mix = nb.node("ShaderNodeMixShader")
    nb.feed(mix.inputs[0], opacity)
    nb.feed(mix.inputs[1], nb.node("ShaderNodeBsdfTransparent").outputs[0])
    nb.feed(mix.inputs[2], bsdf.outputs[0])
    nb.feed(output.inputs["Surface"], mix.outputs[0])

"""The atmosphere: a shell around the planet, as thick as a fraction of its radius.

Cycles renders it as volume scattering whose color is Rayleigh's λ⁻⁴ law (blue scatters most, so the
limb glows blue and light that crosses much air reddens), with a density that falls off exponentially
with height and reaches zero at the shell's edge, so the shell itself never shows. The density is
divided by the shell's thickness in Blender units, so a planet looks the same at any size. EEVEE gets a
rim instead, cheap in a rasteriser: a diffuse layer that is transparent where the shell faces the view
and opaque toward its edge, lit by the scene's lights like the ground; seen from inside the air, a
translucent layer of the air's colour lit through by the sun, in place of the scattered sky. The
material's two outputs are targeted by engine, so each engine picks its own with no switch to flip;
the Style setting can force either on both.
"""

from __future__ import annotations

import math

from . import shells
from .node_builder import NodeBuilder, set_if_changed
from .surface import new_material

WAVELENGTHS_NM = (680.0, 550.0, 440.0)  # red, green, blue
RAYLEIGH_COLOR = tuple((WAVELENGTHS_NM[2] / w) ** 4 for w in WAVELENGTHS_NM) + (1.0,)  # relative to blue
# Ozone's absorption at the same wavelengths (Chappuis band, relative to its green peak): it takes red and
# green out of light that crosses much air, which deepens the limb's blue.
OZONE_ABSORPTION = (0.345, 1.0, 0.045)
OZONE_SHARE = 0.35  # ozone absorption over the air's blue scattering, per unit of density
INNER, INVERSE_FALLOFF, EDGE, NORMALISE, DENSITY, COLOR, OZONE = (
    "Ground", "Inverse Falloff", "Edge Density", "Normalise", "Density", "Air Color", "Ozone")
CYCLES_OUT, EEVEE_OUT, SCATTER, RIM = "Cycles Output", "EEVEE Output", "Scattering", "Rim"
# The rim seen from inside the air (from the ground): the shell's inside is a translucent layer of the
# air's colour, lit through by the sun (bright where the sun is high over it, dark on the night side):
# a rasteriser's stand-in for the sky the volume scatters in Cycles.
INSIDE_SKY = "Sky From Inside"
HAZE_DENSITY = "Haze Density"
# Haze (aerosols, dust) keeps closer to the ground than the air: its density is the air's profile to
# this power, a scale height this many times smaller. Its vertical optical depth is about
# HAZE_DEPTH_PER_UNIT times the Haze setting (0.3 at 1: a hazy day), whatever the radius.
HAZE_PROFILE_POWER = 4.0
HAZE_DEPTH_PER_UNIT = 0.3
# The haze scatters every color alike and joins the air's scattering in one closure: a second volume
# closure (a Mie or Henyey-Greenstein lobe for a forward glow) passes Cycles' closure limit where the
# camera is inside the air, and light is dropped.
DEFAULTS = {"thickness": 0.045, "density": 1.4, "falloff": 0.3}  # a new planet's air
RIM_SHARPNESS = 4.0  # power of the rim's edge factor: how close to the limb the rim shows


def update_atmosphere(planet_obj) -> None:
    props = planet_obj.planet
    if not props.atmosphere:
        shells.remove_shell(planet_obj, "atmosphere_object")
        return
    mat = atmosphere_material(planet_obj)
    shells.ensure_shell(planet_obj, "atmosphere_object", "Atmosphere", mat,
                        props.radius * (1.0 + props.atmosphere_thickness))


def atmosphere_material(planet_obj):
    props = planet_obj.planet
    mat = props.atmosphere_material
    if mat is None:
        mat = new_material(planet_obj, "atmosphere", "Atmosphere")
        _build(mat)
    nodes = mat.node_tree.nodes
    thickness, falloff = props.atmosphere_thickness, max(props.atmosphere_falloff, 1e-3)
    edge = math.exp(-1.0 / falloff)
    set_if_changed(nodes[INNER].outputs[0], 1.0 / (1.0 + thickness))  # the ground, in the shell's own space
    set_if_changed(nodes[INVERSE_FALLOFF].outputs[0], -1.0 / falloff)
    set_if_changed(nodes[EDGE].outputs[0], edge)
    set_if_changed(nodes[NORMALISE].outputs[0], 1.0 / (1.0 - edge))
    # Per Blender unit: the vertical optical depth stays the same whatever the radius.
    set_if_changed(nodes[DENSITY].outputs[0], props.atmosphere_density / max(props.radius * thickness, 1e-9))
    set_if_changed(nodes[COLOR].outputs[0], tuple(props.atmosphere_color))
    if HAZE_DENSITY not in nodes or INSIDE_SKY not in nodes:  # an older air: the same settings, rebuilt
        _build(mat)
        return atmosphere_material(planet_obj)
    haze = props.atmosphere_haze * HAZE_DEPTH_PER_UNIT / _haze_depth(falloff)
    set_if_changed(nodes[HAZE_DENSITY].outputs[0], haze / max(props.radius * thickness, 1e-9))
    _route(mat, props.atmosphere_style)
    return mat


def _build(mat) -> None:
    tree = mat.node_tree
    for node in list(tree.nodes):
        tree.nodes.remove(node)
    nb = NodeBuilder(tree)
    coords = nb.node("ShaderNodeTexCoord")
    r = nb.vector_math("LENGTH", coords.outputs["Object"])  # 1 at the shell, the shell's own unit sphere
    height = nb.map_range(r, nb.value(INNER, 0.97), 1.0)  # 0 on the ground, 1 at the edge
    profile = nb.math("EXPONENT", nb.math("MULTIPLY", height, nb.value(INVERSE_FALLOFF, -4.0)))
    profile = nb.math("MULTIPLY", nb.math("SUBTRACT", profile, nb.value(EDGE, 0.0)), nb.value(NORMALISE, 1.0))
    density = nb.math("MULTIPLY", nb.math("MAXIMUM", profile, 0.0), nb.value(DENSITY, 1.0))
    color = nb.color(COLOR, RAYLEIGH_COLOR)
    haze_profile = nb.math("POWER", nb.math("MAXIMUM", profile, 0.0), HAZE_PROFILE_POWER)
    haze = nb.math("MULTIPLY", haze_profile, nb.value(HAZE_DENSITY, 0.0))
    scatter = nb.node("ShaderNodeVolumeScatter")  # per color: the air's λ⁻⁴ share plus the haze, grey
    nb.feed(scatter.inputs["Color"], nb.vector_math("ADD", nb.vector_math("MULTIPLY", color, density), haze))
    scatter.inputs["Density"].default_value = 1.0
    ozone = nb.node("ShaderNodeVolumeAbsorption", OZONE)
    ozone.inputs["Color"].default_value = tuple(1.0 - a for a in OZONE_ABSORPTION) + (1.0,)  # what passes
    nb.feed(ozone.inputs["Density"], nb.math("MULTIPLY", density, OZONE_SHARE))
    air = nb.node("ShaderNodeAddShader", SCATTER)
    nb.feed(air.inputs[0], scatter.outputs[0])
    nb.feed(air.inputs[1], ozone.outputs[0])
    facing = nb.node("ShaderNodeLayerWeight")
    facing.inputs["Blend"].default_value = 0.5
    rim = nb.math("POWER", nb.math("SUBTRACT", 1.0, facing.outputs["Facing"]), RIM_SHARPNESS)
    diffuse = nb.node("ShaderNodeBsdfDiffuse")
    nb.feed(diffuse.inputs["Color"], color)
    mix = nb.node("ShaderNodeMixShader", RIM)
    nb.feed(mix.inputs[0], rim)
    nb.feed(mix.inputs[1], nb.node("ShaderNodeBsdfTransparent").outputs[0])
    nb.feed(mix.inputs[2], diffuse.outputs[0])
    # Whether the camera is inside the shell: its place (the point, back along the view by the view
    # distance) in the shell's own unit sphere.
    geometry = nb.node("ShaderNodeNewGeometry")
    view_distance = nb.node("ShaderNodeCameraData").outputs["View Distance"]
    back = nb.vector_math("SCALE", geometry.outputs["Incoming"])  # Incoming points toward the camera
    nb.feed(back.node.inputs["Scale"], view_distance)
    eye = nb.vector_math("ADD", geometry.outputs["Position"], back)
    to_shell = nb.node("ShaderNodeVectorTransform", vector_type="POINT", convert_from="WORLD", convert_to="OBJECT")
    nb.feed(to_shell.inputs[0], eye)
    inside = nb.math("LESS_THAN", nb.vector_math("LENGTH", to_shell.outputs[0]), 1.0)
    from_inside = nb.math("MULTIPLY", inside, geometry.outputs["Backfacing"])
    sky = nb.node("ShaderNodeBsdfTranslucent")
    nb.feed(sky.inputs["Color"], color)
    seen = nb.node("ShaderNodeMixShader", INSIDE_SKY)
    nb.feed(seen.inputs[0], from_inside)
    nb.feed(seen.inputs[1], mix.outputs[0])
    nb.feed(seen.inputs[2], sky.outputs[0])
    for name, target in ((CYCLES_OUT, "CYCLES"), (EEVEE_OUT, "EEVEE")):
        nb.node("ShaderNodeOutputMaterial", name, target=target)
    mat.surface_render_method = "BLENDED"  # EEVEE: blend the rim over what is behind
    mat.cycles.volume_step_rate = 4.0  # the air is smooth: coarse steps miss nothing


def _haze_depth(falloff: float, samples: int = 2000) -> float:
    """The haze profile's integral over the shell's height (0 to 1), for its normalisation, by
    trapezoids (the profile is the air's, to HAZE_PROFILE_POWER)."""
    edge = math.exp(-1.0 / falloff)
    values = [max((math.exp(-i / samples / falloff) - edge) / (1.0 - edge), 0.0) ** HAZE_PROFILE_POWER
              for i in range(samples + 1)]
    return (sum(values) - 0.5 * (values[0] + values[-1])) / samples


def _route(mat, style: str) -> None:
    """Link each engine's output to the scattering or the rim, by the Style setting."""
    tree = mat.node_tree
    nodes = tree.nodes
    air = nodes[SCATTER].outputs[0]
    for name, engine in ((CYCLES_OUT, "CYCLES"), (EEVEE_OUT, "EEVEE")):
        out = nodes[name]
        use_volume = style == "VOLUME" or (style == "AUTO" and engine == "CYCLES")
        want = {"Volume": air if use_volume else None,
                "Surface": None if use_volume else nodes[INSIDE_SKY].outputs[0]}
        for socket, source in want.items():
            links = out.inputs[socket].links
            if source is None:
                for link in links:
                    tree.links.remove(link)
            elif not links or links[0].from_socket != source:
                tree.links.new(source, out.inputs[socket])

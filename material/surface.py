"""The planet's surface material, in one node tree with two styles an artist switches between:

- Biomes (the default): a climate from planet-space position and the stored attributes. Temperature
  falls with latitude about the planet's own axis (a Texture Coordinate node's Object output, pointed
  at the planet Empty) and with height (a lapse rate: the snow line); moisture is noise. Together they
  pick ice and snow, tundra, forest, grassland or desert, with beaches at the shore and rock on steep
  ground, every threshold jittered by noise so no border is a clean line.
- Gradient: the height attribute through a color ramp the artist edits, with rock on slopes.

Below sea level, either style is tinted by the water's depth (shallow shelves light, deep basins dark),
and a procedural bump in planet space adds detail finer than the voxels (it never swims: it is fixed to
the planet). The attributes `height` (0 at sea level, 1 at the highest the base terrain reaches) and
`slope` (radians from radial up) are stored on the meshes, so all of it survives baking and export, and
no edit here regenerates geometry.
"""

from __future__ import annotations

import math

import bpy

from ..core.ownership import MATERIAL_POINTERS, MATERIAL_ROLE_PROP, UID_PROP
from .ground_detail import GROUND_DETAIL, ground_detail
from .node_builder import NodeBuilder, set_if_changed, with_nodes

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
STYLE = "Surface Style"  # a Value node: 1 shows the biomes, 0 the gradient
STYLES = ("GRADIENT", "BIOMES")
# The climate's settings, as named Value nodes (the panel edits them through PlanetProperties).
BIOME_VALUES = {
    "Polar Caps": math.radians(64.0),  # latitude where ice reaches sea level
    "Snow Line": 0.9,  # height (fraction of the terrain's reach) where snow starts at the equator
    "Moisture": 0.0,  # added to the moisture noise: wetter (forests) or drier (deserts)
    "Climate Noise": 0.22,  # how far noise moves every climate border
    "Beach Width": 0.035,  # height above sea level that is sand
    "Shelf Depth": 0.25,  # depth (fraction of the terrain's reach) at which the sea looks deep
}
BIOME_COLORS = {
    "Snow": (0.86, 0.89, 0.93, 1.0),
    "Tundra": (0.33, 0.32, 0.25, 1.0),
    "Forest": (0.035, 0.10, 0.03, 1.0),
    "Grassland": (0.16, 0.25, 0.07, 1.0),
    "Desert": (0.62, 0.47, 0.28, 1.0),
    "Beach": (0.70, 0.62, 0.45, 1.0),
    "Shallow Sea": (0.05, 0.32, 0.38, 1.0),
    "Deep Sea": (0.005, 0.03, 0.10, 1.0),
}
# Detail beyond the voxel: a bump of planet-space noise.
DETAIL_STRENGTH, DETAIL_SIZE = "Detail Strength", "Detail Size"
DEFAULT_DETAIL_STRENGTH = 0.6
DETAIL_SIZE_VOXELS = 3.0  # a new planet's detail size, in voxels: just below what the mesh can hold
# Values the planet's settings derive (scene writes and setting edits keep them in step; not the artist's).
SEA_LEVEL, WATER = "Sea Level", "Water"
SNOW_MASK, LATITUDE = "Snow Mask", "Latitude"  # named outputs that benchmarks and compositors read



def new_material(planet_obj, role: str, name: str):
    """A material the planet owns in `role`, tagged so it is found once the planet is deleted."""
    mat = bpy.data.materials.new(f"{planet_obj.name} {name}")
    mat[UID_PROP] = planet_obj.planet.uid  # finds it once the planet is deleted (scene/handlers.py)
    mat[MATERIAL_ROLE_PROP] = role
    with_nodes(mat)
    setattr(planet_obj.planet, MATERIAL_POINTERS[role], mat)
    return mat


def surface_material_if_any(planet_obj):
    """The planet's surface material if it exists (panels must not create data while drawing)."""
    return planet_obj.planet.surface_material


def surface_material(planet_obj) -> bpy.types.Material:
    """The planet's surface material, created on first use."""
    mat = planet_obj.planet.surface_material
    if mat is not None:
        return mat
    mat = new_material(planet_obj, "surface", "Surface")
    try:
        build_surface(mat.node_tree, planet_obj)
        set_gradient(mat, GRADIENTS.get(planet_obj.planet.gradient, GRADIENTS["EARTH"]))
    except Exception:
        bpy.data.materials.remove(mat)  # no half-built material left behind
        raise
    sync_surface(planet_obj)
    return mat


def build_surface(tree, planet_obj) -> None:
    """Every node of the surface material, wired (the Principled BSDF is the one a new material has)."""
    nb = NodeBuilder(tree)
    bsdf = next(n for n in tree.nodes if n.type == "BSDF_PRINCIPLED")
    bsdf.inputs["Roughness"].default_value = 0.85
    height, slope = nb.attribute("height"), nb.attribute("slope")
    coords = nb.node("ShaderNodeTexCoord", "Planet Space")
    coords.object = planet_obj  # latitude about the planet's own axis, wherever its chunks' origins are
    position = coords.outputs["Object"]
    direction = nb.vector_math("NORMALIZE", position)

    # The gradient style: height through the artist's ramp, rock on slopes.
    height_range = nb.node("ShaderNodeMapRange", HEIGHT_RANGE)
    height_range.inputs["From Min"].default_value = 0.0  # sea level, as a fraction of the terrain's reach
    height_range.inputs["From Max"].default_value = 1.0  # the height the gradient ends at
    nb.feed(height_range.inputs["Value"], height)
    ramp = nb.node("ShaderNodeValToRGB", GRADIENT)
    nb.feed(ramp.inputs["Fac"], height_range.outputs["Result"])
    slope_range = nb.node("ShaderNodeMapRange", SLOPE_RANGE)
    slope_range.inputs["From Min"].default_value, slope_range.inputs["From Max"].default_value = DEFAULT_SLOPE_RANGE

    # The biome style. Zero-centred noises jitter every border; their scales are per unit sphere.
    v = {name: nb.value(name, default) for name, default in BIOME_VALUES.items()}
    c = {name: nb.color(name, rgba) for name, rgba in BIOME_COLORS.items()}
    sea_level, water = nb.value(SEA_LEVEL, 0.0), nb.value(WATER, 1.0)
    jitter = nb.math("MULTIPLY", nb.math("SUBTRACT", nb.noise(direction, 7.0, 6.0, 0.55), 0.5), v["Climate Noise"])
    moisture = nb.math("ADD", nb.noise(direction, 2.5, 5.0, 0.5, w=3.7), v["Moisture"])
    z = nb.node("ShaderNodeSeparateXYZ")
    nb.feed(z.inputs[0], direction)
    latitude = nb.math("ABSOLUTE", nb.math("ARCSINE", z.outputs["Z"]), name=LATITUDE)
    land_height = nb.math("MAXIMUM", nb.math("SUBTRACT", height, sea_level), 0.0)
    # Coldness reaches 1 at the polar caps' latitude at sea level, and at the snow line on the equator;
    # it grows with the square of latitude, as the sunlight's warmth falls off slowly near the equator.
    coldness = nb.math("ADD", nb.math("ADD", nb.math("POWER", nb.math("DIVIDE", latitude, v["Polar Caps"]), 2.0),
                                      nb.math("DIVIDE", land_height, v["Snow Line"])), jitter)
    snow = nb.map_range(coldness, 0.97, 1.03, smooth=True)
    tundra = nb.map_range(coldness, 0.80, 0.86, smooth=True)
    wet = nb.map_range(moisture, 0.54, 0.60, smooth=True)
    dry = nb.map_range(moisture, 0.38, 0.44, smooth=True)
    # Deserts belong to warm ground: cold dry land is tundra or steppe, not sand.
    warm = nb.map_range(coldness, 0.75, 0.45, smooth=True)
    desert = nb.math("MULTIPLY", nb.math("SUBTRACT", 1.0, dry), warm)
    shore = nb.math("ADD", sea_level, v["Beach Width"])
    beach = nb.math("MULTIPLY", nb.map_range(nb.math("ADD", height, nb.math("MULTIPLY", jitter, 0.1)),
                                             shore, sea_level, smooth=True), water)
    # Rock where the ground is steep, in both styles: the slope with a jittered threshold.
    nb.feed(slope_range.inputs["Value"], nb.math("ADD", slope, nb.math("MULTIPLY", jitter, 1.2)))
    steep = slope_range.outputs["Result"]
    color = nb.mix_color(nb.math("SUBTRACT", 1.0, desert), c["Desert"], c["Grassland"])
    color = nb.mix_color(wet, color, c["Forest"])
    color = nb.mix_color(tundra, color, c["Tundra"])
    color = nb.mix_color(beach, color, c["Beach"])
    style = nb.value(STYLE, 1.0)
    styled = nb.mix_color(style, ramp.outputs["Color"], color)
    # Rock on steep ground in both styles (the Rock Mix node's B input is the rock color).
    rock_mix = nb.node("ShaderNodeMix", ROCK_MIX, data_type="RGBA")
    rock_mix.inputs[7].default_value = (0.22, 0.20, 0.19, 1.0)
    nb.feed(rock_mix.inputs[0], steep)
    nb.feed(rock_mix.inputs[6], styled)
    snow_cover = nb.math("MULTIPLY", snow, nb.math("SUBTRACT", 1.0, nb.math("MULTIPLY", steep, 0.6)),
                         name=SNOW_MASK)
    styled = nb.mix_color(nb.math("MULTIPLY", snow_cover, style), rock_mix.outputs[2], c["Snow"])

    # Under water: the color seen through the sea, by depth below sea level.
    depth = nb.math("SUBTRACT", sea_level, height)
    deep = nb.map_range(depth, 0.0, v["Shelf Depth"], smooth=True)
    sea = nb.mix_color(deep, c["Shallow Sea"], c["Deep Sea"])
    under = nb.math("MULTIPLY", nb.map_range(depth, -0.002, 0.004), water)
    through = nb.math("MULTIPLY", under, nb.map_range(depth, 0.0, v["Shelf Depth"], 0.55, 1.0))
    # Ground detail near the camera, by what covers the ground (biomes; the gradient style: rock and
    # plants), none under water.
    dry_land = nb.math("SUBTRACT", 1.0, under)
    bare = nb.math("MULTIPLY", nb.math("SUBTRACT", 1.0, steep), nb.math("SUBTRACT", 1.0, snow_cover))
    sand = nb.math("MULTIPLY", nb.math("MULTIPLY", nb.math("MAXIMUM", desert, beach), style), bare)
    plants = nb.math("MULTIPLY", nb.math("MULTIPLY", bare, nb.math("SUBTRACT", 1.0, sand)), dry_land)
    ground, ground_height = ground_detail(
        nb, position, planet_obj.planet.voxel_size, plants, nb.math("MULTIPLY", sand, dry_land),
        nb.math("MULTIPLY", steep, dry_land), nb.math("MULTIPLY", nb.math("MULTIPLY", snow_cover, style), dry_land))
    detailed = nb.node("ShaderNodeMix", data_type="RGBA", blend_type="MULTIPLY")
    detailed.inputs[0].default_value = 1.0
    nb.feed(detailed.inputs[6], nb.mix_color(through, styled, sea))
    nb.feed(detailed.inputs[7], ground)
    nb.feed(bsdf.inputs["Base Color"], detailed.outputs[2])

    # Detail beyond the voxel: planet-space noise (in Blender units, so it is fixed to the ground).
    size = nb.value(DETAIL_SIZE, DETAIL_SIZE_VOXELS * planet_obj.planet.voxel_size)
    detail = nb.noise(position, nb.math("DIVIDE", 1.0, size), 8.0, 0.6)
    bump = nb.node("ShaderNodeBump", "Detail Bump")
    nb.feed(bump.inputs["Strength"], nb.math("MULTIPLY", nb.value(DETAIL_STRENGTH, DEFAULT_DETAIL_STRENGTH),
                                             nb.math("SUBTRACT", 1.0, under)))
    nb.feed(bump.inputs["Distance"], nb.math("MULTIPLY", size, 0.5))
    nb.feed(bump.inputs["Height"], detail)
    ground_bump = nb.node("ShaderNodeBump", "Ground Bump")  # heights in Blender units: Distance 1
    nb.feed(ground_bump.inputs["Height"], ground_height)
    nb.feed(ground_bump.inputs["Normal"], bump.outputs["Normal"])
    nb.feed(bsdf.inputs["Normal"], ground_bump.outputs["Normal"])


def sync_surface(planet_obj) -> None:
    """Set the values the material derives from the planet's settings: sea level in height units, and
    whether there is water at all (no ocean: no beaches, no tint below sea level)."""
    mat = planet_obj.planet.surface_material
    if mat is None or SEA_LEVEL not in mat.node_tree.nodes:
        return
    props = planet_obj.planet
    nodes = mat.node_tree.nodes
    try:
        planet, _ = props.to_settings()
        reach = max(planet.noise.elevation_bound, 1e-9)
    except ValueError:
        return  # the panel shows the error; the material keeps its last good values
    sea, wet = props.ocean_level / reach, 1.0 if props.ocean else 0.0
    set_if_changed(nodes[SEA_LEVEL].outputs[0], sea)
    set_if_changed(nodes[WATER].outputs[0], wet)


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


def _value(nodes, name: str) -> float:
    return nodes[name].outputs[0].default_value


def look_of(mat) -> dict:
    """The artist-editable look of a surface material as plain data: the style, the ramp's stops and
    interpolation, the height and slope ranges, the rock color, the climate's values and colors and
    the detail (presets store it)."""
    nodes = mat.node_tree.nodes
    ramp = nodes[GRADIENT].color_ramp
    height, slope = nodes[HEIGHT_RANGE].inputs, nodes[SLOPE_RANGE].inputs
    look = {
        "ramp": [[round(e.position, 6), [round(c, 6) for c in e.color]] for e in ramp.elements],
        "interpolation": ramp.interpolation,
        "height_range": [height["From Min"].default_value, height["From Max"].default_value],
        "slope_range": [slope["From Min"].default_value, slope["From Max"].default_value],
        "rock": [round(c, 6) for c in nodes[ROCK_MIX].inputs[7].default_value],
    }
    if STYLE in nodes:  # materials made before the biomes have only the gradient
        look["style"] = STYLES[round(_value(nodes, STYLE))]
        look["biomes"] = {name: round(_value(nodes, name), 6) for name in BIOME_VALUES}
        look["colors"] = {name: [round(c, 6) for c in nodes[name].outputs[0].default_value] for name in BIOME_COLORS}
        look["detail"] = [round(_value(nodes, DETAIL_STRENGTH), 6), round(_value(nodes, DETAIL_SIZE), 6)]
    if GROUND_DETAIL in nodes:
        look["ground_detail"] = round(_value(nodes, GROUND_DETAIL), 6)
    return look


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
    if STYLE not in nodes:
        return
    if "style" in look:
        nodes[STYLE].outputs[0].default_value = float(STYLES.index(look["style"]))
    for name, value in look.get("biomes", {}).items():
        nodes[name].outputs[0].default_value = float(value)
    for name, rgba in look.get("colors", {}).items():
        nodes[name].outputs[0].default_value = tuple(rgba)
    if "detail" in look:
        nodes[DETAIL_STRENGTH].outputs[0].default_value, nodes[DETAIL_SIZE].outputs[0].default_value = look["detail"]
    if "ground_detail" in look and GROUND_DETAIL in nodes:
        nodes[GROUND_DETAIL].outputs[0].default_value = float(look["ground_detail"])


def upgrade_surface(planet_obj) -> None:
    """Give a surface material made before the biomes their nodes, keeping the artist's gradient,
    ranges and rock color, and showing the gradient as before."""
    mat = planet_obj.planet.surface_material
    if mat is None or STYLE in mat.node_tree.nodes:
        return
    look = look_of(mat)
    for node in [n for n in mat.node_tree.nodes if n.type not in ("BSDF_PRINCIPLED", "OUTPUT_MATERIAL")]:
        mat.node_tree.nodes.remove(node)
    build_surface(mat.node_tree, planet_obj)
    apply_look(mat, {**look, "style": "GRADIENT"})
    sync_surface(planet_obj)

"""The planet's look as the panel shows it: the surface material's gradient, biomes and detail, the
ocean, the atmosphere and the clouds. A mixin of PlanetProperties (Object.planet), so every setting
keeps its place in saved files and presets; none of them regenerates geometry."""

from __future__ import annotations

import json

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty

from ..material.atmosphere import DEFAULTS as AIR
from ..material.atmosphere import RAYLEIGH_COLOR
from ..material.clouds import DEFAULTS as CLOUDS
from ..material.ground_detail import DEFAULT_GROUND_DETAIL, GROUND_DETAIL
from ..material.surface import BIOME_VALUES, DEFAULT_DETAIL_STRENGTH, DETAIL_SIZE, DETAIL_STRENGTH


def _gradient_changed(self, context):
    # Choosing a gradient preset is the one edit that replaces the ramp (undoable like any property).
    from ..material import surface

    if self.gradient != "CUSTOM":
        surface.set_gradient(surface.surface_material(self.id_data), surface.GRADIENTS[self.gradient])


def _look_changed(self, context):
    # The ocean, atmosphere and clouds, and what the surface derives from them (the shore, the sea
    # tint); never the terrain, nor the artist's ramp.
    from ..material.look import update_look

    update_look(self.id_data)


def _get_look(self) -> str:
    from ..material import surface

    mat = self.surface_material
    return json.dumps(surface.look_of(mat)) if mat is not None else ""


def _set_look(self, value: str) -> None:
    from ..material import surface

    if value:
        surface.apply_look(surface.surface_material(self.id_data), json.loads(value))


def _surface_value(node: str, name: str, description: str, default: float, **options):
    """A setting shown for one of the surface material's named values (read and written there)."""
    def get(self):
        mat = self.surface_material
        if mat is None or node not in mat.node_tree.nodes:
            return default
        return mat.node_tree.nodes[node].outputs[0].default_value

    def set(self, value):
        from ..material import surface

        nodes = surface.surface_material(self.id_data).node_tree.nodes
        if node in nodes:
            nodes[node].outputs[0].default_value = value

    return FloatProperty(name=name, description=description, get=get, set=set, **options)


def _get_style(self) -> int:
    from ..material import surface

    mat = self.surface_material
    if mat is None or surface.STYLE not in mat.node_tree.nodes:
        return 1 if mat is None else 0  # a new planet shows biomes; an older material only has the gradient
    return round(mat.node_tree.nodes[surface.STYLE].outputs[0].default_value)


def _set_style(self, value: int) -> None:
    from ..material import surface

    nodes = surface.surface_material(self.id_data).node_tree.nodes
    if surface.STYLE in nodes:
        nodes[surface.STYLE].outputs[0].default_value = float(value)


def _slope_property(index: int, name: str, description: str):
    """An angle shown for one end of the surface material's slope range (read and written there)."""
    socket = "From Min" if index == 0 else "From Max"

    def get(self):
        from ..material import surface

        mat = self.surface_material
        if mat is None:
            return surface.DEFAULT_SLOPE_RANGE[index]
        return mat.node_tree.nodes[surface.SLOPE_RANGE].inputs[socket].default_value

    def set(self, value):
        from ..material import surface

        surface.surface_material(self.id_data).node_tree.nodes[surface.SLOPE_RANGE].inputs[socket].default_value = value

    return FloatProperty(name=name, description=description, subtype="ANGLE", min=0.0, max=1.5708, soft_min=0.0,
                         soft_max=1.5708, get=get, set=set)


class PlanetLookProperties:
    # Look: material and ocean (never regenerates geometry).
    gradient: EnumProperty(
        name="Gradient", description="Colors by height; choosing one replaces the ramp below, which is yours "
        "to edit",
        items=[("EARTH", "Earth", ""), ("MOON", "Moon", ""), ("ICE", "Ice", ""), ("DESERT", "Desert", ""),
               ("LAVA", "Lava", ""), ("CUSTOM", "Custom", "Keep the ramp as edited")],
        default="EARTH", update=_gradient_changed)
    look: StringProperty(
        name="Look", description="The surface material's ramp, ranges and rock color as JSON (presets store it)",
        get=_get_look, set=_set_look, options={"HIDDEN", "SKIP_SAVE"})
    rock_slope_start: _slope_property(0, "Rock From Slope", "Steepness where bare rock starts to show")
    rock_slope_full: _slope_property(1, "All Rock At", "Steepness from which the ground is all rock")
    ocean: BoolProperty(name="Ocean", description="A water sphere at sea level", default=True,
                        update=_look_changed)
    ocean_level: FloatProperty(name="Sea Level", description="Ocean surface above the planet radius (just "
                               "above it by default, so flat lowlands are under water, not level with it)",
                               default=2.0, soft_min=-200.0, soft_max=200.0, unit="LENGTH", update=_look_changed)
    ocean_color: bpy.props.FloatVectorProperty(name="Water Color", description="Color of the water",
                                               subtype="COLOR", size=4, min=0.0, max=1.0,
                                               default=(0.02, 0.10, 0.22, 1.0), update=_look_changed)
    ocean_emission: FloatProperty(name="Water Glow", description="Emission strength of the ocean (lava seas)",
                                  default=0.0, min=0.0, soft_min=0.0, soft_max=20.0, update=_look_changed)

    surface_style: EnumProperty(
        name="Surface", description="How the ground is colored",
        items=[("GRADIENT", "Gradient", "One color ramp by height, rock on slopes"),
               ("BIOMES", "Biomes", "A climate by latitude, height and moisture: ice, tundra, forest, "
                "grassland, desert, beaches and rock")],
        get=_get_style, set=_set_style, options={"SKIP_SAVE"})
    polar_caps: _surface_value(
        "Polar Caps", "Polar Caps", "Latitude from which ice covers the ground at sea level",
        BIOME_VALUES["Polar Caps"], subtype="ANGLE", min=0.05, max=1.5708)
    snow_line: _surface_value(
        "Snow Line", "Snow Line", "Height (share of the terrain's reach) above which there is snow at the "
        "equator; it comes lower toward the poles", BIOME_VALUES["Snow Line"], min=0.01, soft_max=2.0)
    moisture: _surface_value(
        "Moisture", "Moisture", "Wetter (more forest) or drier (more desert) than the noise alone",
        BIOME_VALUES["Moisture"], soft_min=-0.3, soft_max=0.3)
    climate_noise: _surface_value(
        "Climate Noise", "Border Noise", "How far noise moves the borders between climates",
        BIOME_VALUES["Climate Noise"], min=0.0, soft_max=1.0)
    beach_width: _surface_value(
        "Beach Width", "Beach Width", "Height above sea level that is sand (share of the terrain's reach)",
        BIOME_VALUES["Beach Width"], min=0.0, soft_max=0.2)
    shelf_depth: _surface_value(
        "Shelf Depth", "Deep Water From", "Depth below sea level (share of the terrain's reach) at which "
        "the sea looks deep; shallower shelves show lighter", BIOME_VALUES["Shelf Depth"], min=1e-3, soft_max=1.0)
    detail_strength: _surface_value(
        DETAIL_STRENGTH, "Detail", "Strength of the bump that adds detail finer than the voxels (0: off)",
        DEFAULT_DETAIL_STRENGTH, min=0.0, soft_max=2.0)
    detail_size: _surface_value(
        DETAIL_SIZE, "Detail Size", "Size of the bump's largest features", 24.0, min=1e-3, soft_max=200.0,
        unit="LENGTH")
    ground_detail: _surface_value(
        GROUND_DETAIL, "Ground Detail", "Texture near the camera, by what covers the ground: patches and "
        "grain on plants, ripples on sand, strata and cracks on rock (0: off)", DEFAULT_GROUND_DETAIL,
        min=0.0, soft_max=2.0)

    atmosphere: BoolProperty(name="Atmosphere", description="A shell of air that scatters blue light: a "
                             "glowing limb, and a bluer disc", default=True, update=_look_changed)
    atmosphere_style: EnumProperty(
        name="Style", description="How the air is drawn",
        items=[("AUTO", "Automatic", "Volume scattering in Cycles, a rim in EEVEE"),
               ("VOLUME", "Volume", "Volume scattering in every engine"),
               ("RIM", "Rim", "A lit rim in every engine (fastest)")],
        default="AUTO", update=_look_changed)
    atmosphere_thickness: FloatProperty(
        name="Thickness", description="Height of the air above sea level, as a share of the radius",
        default=AIR["thickness"], min=1e-3, max=1.0, soft_max=0.2, subtype="FACTOR", update=_look_changed)
    atmosphere_density: FloatProperty(
        name="Density", description="How much light the air scatters (the same look at any radius)",
        default=AIR["density"], min=0.0, soft_max=5.0, update=_look_changed)
    atmosphere_falloff: FloatProperty(
        name="Falloff", description="Scale height as a share of the thickness: smaller keeps the air "
        "closer to the ground", default=AIR["falloff"], min=0.01, max=2.0, update=_look_changed)
    atmosphere_haze: FloatProperty(
        name="Haze", description="Aerosols and dust near the ground, in Cycles: distant terrain fades toward "
        "the sky and the sun gets a glow (0: clear air; 1: a hazy day)", default=0.0, min=0.0, soft_max=3.0,
        update=_look_changed)
    atmosphere_color: bpy.props.FloatVectorProperty(
        name="Air Color", description="Scattering per color: Rayleigh's λ⁻⁴ by default (blue scatters most)",
        subtype="COLOR", size=4, min=0.0, max=1.0, default=RAYLEIGH_COLOR, update=_look_changed)
    clouds: BoolProperty(name="Clouds", description="A shell of clouds from seeded noise, casting shadows",
                         default=True, update=_look_changed)
    cloud_coverage: FloatProperty(name="Coverage", description="Share of the sky that is cloud",
                                  default=CLOUDS["coverage"], min=0.0, max=1.0, subtype="FACTOR",
                                  update=_look_changed)
    cloud_height: FloatProperty(name="Height", description="Height of the clouds above the highest terrain, "
                                "as a share of the radius", default=CLOUDS["height"], min=0.0, soft_max=0.05,
                                precision=4, update=_look_changed)
    cloud_scale: FloatProperty(name="Scale", description="Number of cloud systems across the planet",
                               default=CLOUDS["scale"], min=0.1, soft_max=20.0, update=_look_changed)
    cloud_seed: IntProperty(name="Cloud Seed", description="Seed of the cloud pattern", default=0, min=0,
                            soft_max=9999, update=_look_changed)
    cloud_opacity: FloatProperty(name="Opacity", description="How much light a cloud stops", default=CLOUDS["opacity"],
                                 min=0.0, max=1.0, subtype="FACTOR", update=_look_changed)

"""Planet settings stored on the planet Empty (Object.planet), converted to the pure core's dataclasses."""

from __future__ import annotations

import re

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty

from ..core.settings import (
    CRATER_FIELDS,
    CRATER_FINE,
    CRATER_MAX_DEPTH,
    CRATER_RADIUS,
    MAX_OCTAVES,
    LodSettings,
    NoiseSettings,
    PlanetSettings,
    TerrainLayers,
)
from .edits import PlanetBrushSettings, stored_edits
from .look import PlanetLookProperties

# The defaults of every generation setting are the core dataclasses' own: a script that builds
# PlanetSettings() gets the planet the Add menu makes.
PLANET, NOISE, LAYERS, LOD = PlanetSettings(), NoiseSettings(), TerrainLayers(), LodSettings()
LAYER_PROPERTIES = tuple(TerrainLayers.__dataclass_fields__)
# The terrain layers' toggles as the panel labels them (its sub-panels are named so too).
TOGGLE_LABELS = {"continents": "Continents", "ridges": "Ridged Mountains", "warp": "Domain Warp",
                 "terraces": "Terraces", "caves": "Caves", "erosion": "Erosion", "craters": "Craters"}
# Every setting a preset stores (everything but the planet's identity and live state).
# The look last: it sets the ramp after the gradient has.
PRESET_PROPERTIES = (
    "radius", "voxel_size", "render_voxel_size", "seed", "frequency", "amplitude", "octaves", "lacunarity",
    "persistence", "min_height", *LAYER_PROPERTIES, "gradient", "ocean", "ocean_level", "ocean_color",
    "ocean_emission", "atmosphere", "atmosphere_style", "atmosphere_thickness", "atmosphere_density",
    "atmosphere_falloff", "atmosphere_haze", "atmosphere_color", "clouds", "cloud_coverage", "cloud_height",
    "cloud_scale", "cloud_seed", "cloud_opacity", "rings", "render_rings", "max_levels", "hysteresis",
    "transition_cells", "well_shaped_triangles", "look",
)


def _plain(value):
    """Blender property values as the plain Python types the dataclasses validate."""
    return value if isinstance(value, (bool, int)) else float(value)


def _radius_changed(self, context):
    # The Empty's sphere shows the planet's size in the viewport.
    self.id_data.empty_display_size = self.radius
    _settings_changed(self, context)  # the sea, air and clouds follow at once; the terrain regenerates


# Who hears of a setting that regenerates the planet: the scene's live timer (scene/handlers.py adds
# it), which re-plans live planets and regenerates the others once the edits pause. The properties sit
# below the scene and call it only through this list.
SETTINGS_LISTENERS: list = []


def _settings_changed(self, context):
    # The look first (the shells follow the radius, the sea level the relief's reach), then whoever
    # regenerates the terrain.
    from ..material.look import update_look

    update_look(self.id_data)
    for listener in SETTINGS_LISTENERS:
        listener(self.id_data)


def _size_of(frequency: str, name: str, description: str, soft_min: float, soft_max: float):
    """A length shown instead of a stored frequency: its inverse, read and written through it."""
    def get(self):
        return 1.0 / getattr(self, frequency)

    def set(self, value):
        setattr(self, frequency, 1.0 / max(value, 1e-6))

    return FloatProperty(name=name, description=description, get=get, set=set, min=1e-3, soft_min=soft_min,
                         soft_max=soft_max, unit="LENGTH")


class PlanetProperties(PlanetLookProperties, bpy.types.PropertyGroup):
    is_planet: BoolProperty(name="Is Planet", default=False, options={"HIDDEN"})
    uid: StringProperty(name="Planet ID", options={"HIDDEN"})
    # What the planet owns, by pointer: renaming, appending and undo carry them with the planet.
    chunk_collection: bpy.props.PointerProperty(type=bpy.types.Collection, name="Chunks", options={"HIDDEN"})
    surface_material: bpy.props.PointerProperty(type=bpy.types.Material, name="Surface", options={"HIDDEN"})
    ocean_material: bpy.props.PointerProperty(type=bpy.types.Material, name="Water", options={"HIDDEN"})
    ocean_object: bpy.props.PointerProperty(type=bpy.types.Object, name="Ocean Object", options={"HIDDEN"})
    atmosphere_material: bpy.props.PointerProperty(type=bpy.types.Material, name="Air", options={"HIDDEN"})
    atmosphere_object: bpy.props.PointerProperty(type=bpy.types.Object, name="Atmosphere Object",
                                                 options={"HIDDEN"})
    clouds_material: bpy.props.PointerProperty(type=bpy.types.Material, name="Cloud Material", options={"HIDDEN"})
    clouds_object: bpy.props.PointerProperty(type=bpy.types.Object, name="Clouds Object", options={"HIDDEN"})
    converted: BoolProperty(name="Converted to Mesh", description="The planet was converted to meshes: its "
                            "live chunks are hidden and nothing regenerates until it is restored",
                            default=False, options={"HIDDEN"})
    converted_collection: bpy.props.PointerProperty(type=bpy.types.Collection, name="Converted Meshes",
                                                    options={"HIDDEN"})

    radius: FloatProperty(
        name="Radius", description="Sea-level radius of the planet: the sphere the terrain rises from",
        default=PLANET.radius, min=1e-3, soft_min=10.0, soft_max=1e6, unit="LENGTH", update=_radius_changed)
    voxel_size: FloatProperty(
        name="Voxel Size", description="Edge of one finest voxel in the viewport; chunks near the viewer use "
        "this size", default=PLANET.voxel_size, min=1e-4, soft_min=0.5, soft_max=200.0, unit="LENGTH",
        update=_settings_changed)
    render_voxel_size: FloatProperty(
        name="Render Voxel Size", description="Edge of one finest voxel in renders and conversions to mesh "
        "(like a Subdivision modifier's render levels); 0 uses the viewport's", default=0.0, min=0.0,
        soft_min=0.0, soft_max=200.0, unit="LENGTH")

    seed: IntProperty(name="Seed", description="Noise seed: each seed is a different planet",
                      default=NOISE.seed, soft_min=0, soft_max=9999, update=_settings_changed)
    frequency: FloatProperty(
        name="Frequency", description="Cycles per unit of the first noise octave (Feature Size is its inverse)",
        default=NOISE.frequency, min=1e-9, soft_min=1e-6, soft_max=0.1, precision=6, update=_settings_changed)
    feature_size: _size_of("frequency", "Feature Size", "Width of the largest hills and valleys (the first "
                           "octave's wavelength)", 10.0, 20000.0)
    amplitude: FloatProperty(
        name="Amplitude", description="Height of the tallest terrain above sea level",
        default=NOISE.amplitude, min=0.0, soft_min=0.0, soft_max=2000.0, unit="LENGTH", update=_settings_changed)
    octaves: IntProperty(name="Octaves", description="Number of noise layers, each finer than the last",
                         default=NOISE.octaves, min=1, max=MAX_OCTAVES, update=_settings_changed)
    lacunarity: FloatProperty(name="Lacunarity", description="Frequency multiplier between octaves",
                              default=NOISE.lacunarity, min=1.0, soft_min=1.5, soft_max=3.0, update=_settings_changed)
    persistence: FloatProperty(name="Persistence", description="Amplitude multiplier between octaves",
                               default=NOISE.persistence, min=1e-3, max=1.0, soft_min=0.2, soft_max=0.8,
                               update=_settings_changed)
    min_height: FloatProperty(
        name="Minimum Height", description="Noise below this fraction stays at sea level (flat plains)",
        default=NOISE.min_height, min=0.0, max=0.99, subtype="FACTOR", update=_settings_changed)

    # Terrain layers (core.settings.TerrainLayers documents each), grouped under their toggles.
    continents: BoolProperty(name=TOGGLE_LABELS["continents"], description="Low-frequency land/sea mask: seas "
                             "sink to an ocean floor", default=LAYERS.continents, update=_settings_changed)
    continent_seed: IntProperty(name="Continent Seed", description="Seed of the continent mask",
                                default=LAYERS.continent_seed, soft_min=0, soft_max=9999, update=_settings_changed)
    continent_frequency: FloatProperty(name="Continent Frequency", description="Cycles per unit of the continent "
                                       "mask (Continent Size is its inverse)", default=LAYERS.continent_frequency,
                                       min=1e-9, soft_min=1e-6, soft_max=0.01, precision=6, update=_settings_changed)
    continent_size: _size_of("continent_frequency", "Continent Size", "Width of a continent or an ocean",
                             100.0, 100000.0)
    continent_threshold: FloatProperty(name="Land Threshold", description="Higher means less land (-1 to 1)",
                                       default=LAYERS.continent_threshold, min=-1.0, max=1.0,
                                       update=_settings_changed)
    ocean_depth: FloatProperty(name="Ocean Depth", description="How far the sea floor sinks below sea level",
                               default=LAYERS.ocean_depth, min=0.0, soft_min=0.0, soft_max=1000.0, unit="LENGTH",
                               update=_settings_changed)
    ridges: BoolProperty(name=TOGGLE_LABELS["ridges"], description="Sharp mountain crests from ridged multifractal "
                         "noise", default=LAYERS.ridges, update=_settings_changed)
    ridge_height: FloatProperty(name="Ridge Height", description="Height the ridges add at their crests",
                                default=LAYERS.ridge_height, min=0.0, soft_min=0.0, soft_max=1000.0, unit="LENGTH",
                                update=_settings_changed)
    warp: BoolProperty(name=TOGGLE_LABELS["warp"], description="Warp the terrain noise sideways: folds the surface "
                       "into overhangs and arches", default=LAYERS.warp, update=_settings_changed)
    warp_seed: IntProperty(name="Warp Seed", description="Seed of the warp field", default=LAYERS.warp_seed,
                           soft_min=0, soft_max=9999, update=_settings_changed)
    warp_frequency: FloatProperty(name="Warp Frequency", description="Cycles per unit of the warp field (Warp "
                                  "Size is its inverse)", default=LAYERS.warp_frequency, min=1e-9, soft_min=1e-6,
                                  soft_max=0.1, precision=6, update=_settings_changed)
    warp_size: _size_of("warp_frequency", "Warp Size", "Width of the folds the warp makes", 10.0, 10000.0)
    warp_amplitude: FloatProperty(name="Warp Strength", description="How far the terrain is pushed sideways",
                                  default=LAYERS.warp_amplitude, min=0.0, soft_min=0.0, soft_max=500.0,
                                  unit="LENGTH", update=_settings_changed)
    terraces: BoolProperty(name=TOGGLE_LABELS["terraces"], description="Flat steps with cliffs between them",
                           default=LAYERS.terraces, update=_settings_changed)
    terrace_step: FloatProperty(name="Terrace Height", description="Height of one terrace",
                                default=LAYERS.terrace_step, min=1e-3, soft_min=1.0, soft_max=500.0, unit="LENGTH",
                                update=_settings_changed)
    terrace_sharpness: FloatProperty(name="Cliff Share", description="Fraction of each step that is cliff",
                                     default=LAYERS.terrace_sharpness, min=0.01, max=1.0, subtype="FACTOR",
                                     update=_settings_changed)
    caves: BoolProperty(name=TOGGLE_LABELS["caves"], description="Tunnels and caverns carved below the surface",
                        default=LAYERS.caves, update=_settings_changed)
    cave_seed: IntProperty(name="Cave Seed", description="Seed of the cave noise", default=LAYERS.cave_seed,
                           soft_min=0, soft_max=9999, update=_settings_changed)
    cave_frequency: FloatProperty(name="Cave Frequency", description="Cycles per unit of the cave noise (Cave "
                                  "Spacing is its inverse)", default=LAYERS.cave_frequency, min=1e-9,
                                  soft_min=1e-5, soft_max=0.1, precision=5, update=_settings_changed)
    cave_size: _size_of("cave_frequency", "Cave Spacing", "Distance between neighbouring tunnels", 10.0, 2000.0)
    cave_thickness: FloatProperty(name="Tunnel Width", description="Tunnel width, in noise units",
                                  default=LAYERS.cave_thickness, min=0.01, max=0.99, soft_min=0.05, soft_max=0.5,
                                  update=_settings_changed)
    cave_depth_min: FloatProperty(name="Cave Crust", description="Rock kept above every cave",
                                  default=LAYERS.cave_depth_min, min=0.0, soft_min=0.0, soft_max=200.0,
                                  unit="LENGTH", update=_settings_changed)
    cave_depth_max: FloatProperty(name="Cave Depth", description="Deepest the caves reach below the surface",
                                  default=LAYERS.cave_depth_max, min=0.0, soft_min=0.0, soft_max=1000.0,
                                  unit="LENGTH", update=_settings_changed)
    erosion: BoolProperty(name=TOGGLE_LABELS["erosion"], description="An eroded look without simulation: steep "
                          "slopes and lowlands lose the finer detail, so valleys are smooth and peaks sharp",
                          default=LAYERS.erosion, update=_settings_changed)
    erosion_strength: FloatProperty(name="Slope Smoothing", description="How strongly steep ground smooths the "
                                    "finer detail on it", default=LAYERS.erosion_strength, min=0.0, soft_min=0.0,
                                    soft_max=10.0, update=_settings_changed)
    erosion_valleys: FloatProperty(name="Valley Smoothing", description="How far the finer detail fades out "
                                   "in the lowlands", default=LAYERS.erosion_valleys, min=0.0, max=1.0,
                                   subtype="FACTOR", update=_settings_changed)
    erosion_plains: FloatProperty(name="Coastal Plains", description="Land below this height (a share of the "
                                  "terrain's reach) flattens toward the shore, as sediment fills the lowlands",
                                  default=LAYERS.erosion_plains, min=0.0, soft_min=0.0, soft_max=2.0,
                                  update=_settings_changed)
    erosion_peaks: FloatProperty(name="Peak Sharpness", description="Widen the valleys and sharpen the peaks "
                                 "(heights blended toward their square)", default=LAYERS.erosion_peaks, min=0.0,
                                 max=1.0, subtype="FACTOR", update=_settings_changed)
    craters: BoolProperty(name=TOGGLE_LABELS["craters"], description="Impact craters: bowls with raised rims, "
                          f"from basins to small pits, at {CRATER_FIELDS} scales", default=LAYERS.craters,
                          update=_settings_changed)
    crater_seed: IntProperty(name="Crater Seed", description="Seed of the crater fields", default=LAYERS.crater_seed,
                             soft_min=0, soft_max=9999, update=_settings_changed)
    crater_frequency: FloatProperty(name="Crater Frequency", description="Cells per unit of the largest craters, "
                                    "one crater per cell (Crater Spacing is its inverse)",
                                    default=LAYERS.crater_frequency, min=1e-9, soft_min=1e-5, soft_max=0.1,
                                    precision=6, update=_settings_changed)
    crater_size: _size_of("crater_frequency", "Crater Spacing", f"Cell of the largest craters (the largest is "
                          f"{2 * CRATER_RADIUS:g} of it across); {CRATER_FIELDS - 1} finer fields, each "
                          f"{CRATER_FINE:g} times smaller, hold the smaller ones", 10.0, 20000.0)
    crater_depth: FloatProperty(name="Crater Depth", description="Bowl depth as a share of the crater's radius",
                                default=LAYERS.crater_depth, min=0.0, max=CRATER_MAX_DEPTH, subtype="FACTOR",
                                update=_settings_changed)
    crater_rim: FloatProperty(name="Rim Height", description="Rim height as a share of the bowl's depth",
                              default=LAYERS.crater_rim, min=0.0, max=1.0, subtype="FACTOR",
                              update=_settings_changed)

    rings: IntProperty(name="Rings", description="Half-width of every level's cube, in its chunks: "
                       "more rings keep detail further out (and cost more chunks)",
                       default=LOD.rings, min=1, max=16, update=_settings_changed)
    render_rings: IntProperty(name="Render Rings", description="Rings in renders and conversions to mesh; "
                              "0 uses the viewport's", default=0, min=0, max=16)
    max_levels: IntProperty(name="Max Levels", description="Most LOD levels; coarser ones cover the planet",
                            default=LOD.max_levels, min=1, max=32, update=_settings_changed)
    hysteresis: FloatProperty(
        name="Hysteresis", description="How far (in chunks) the viewer may move before LOD is re-planned",
        default=LOD.hysteresis, min=0.0, max=0.49, update=_settings_changed)
    transition_cells: BoolProperty(
        name="Seamless Levels", description="Join chunks of different sizes with Transvoxel transition "
        "cells, so no cracks open where levels meet (off: plain chunks, for comparison)",
        default=LOD.transition_cells, update=_settings_changed)
    well_shaped_triangles: BoolProperty(
        name="Well-Shaped Triangles", description="Keep surface crossings away from the voxel corners and "
        "give transition cells room along chunk borders, so the mesh has no sliver triangles (off: the plain "
        "mesher, for comparison)", default=PLANET.well_shaped_triangles, update=_settings_changed)
    viewer: EnumProperty(
        name="Viewer", description="Where LOD is centred",
        items=[("CAMERA", "Scene Camera", "Follow the scene camera (renders, animations)"),
               ("VIEWPORT", "Viewport", "Follow the active 3D viewport's view while live")],
        default="CAMERA", update=_settings_changed)
    live: BoolProperty(name="Live", description="Keep refreshing chunks as the viewer moves",
                       default=False, options={"SKIP_SAVE"})

    def to_settings(self, render: bool = False) -> tuple[PlanetSettings, LodSettings]:
        """Frozen, validated settings (render: with the render detail); raises ValueError naming the
        field that is wrong as the panel labels it."""
        try:
            return self._settings(render)
        except ValueError as exc:
            raise ValueError(labelled(str(exc))) from None

    def _settings(self, render: bool) -> tuple[PlanetSettings, LodSettings]:
        noise = NoiseSettings(seed=int(self.seed), frequency=float(self.frequency),
                              amplitude=float(self.amplitude), octaves=int(self.octaves),
                              lacunarity=float(self.lacunarity), persistence=float(self.persistence),
                              min_height=float(self.min_height))
        layers = TerrainLayers(**{name: _plain(getattr(self, name)) for name in LAYER_PROPERTIES})
        voxel = float(self.render_voxel_size) if render and self.render_voxel_size > 0 else float(self.voxel_size)
        rings = int(self.render_rings) if render and self.render_rings > 0 else int(self.rings)
        planet = PlanetSettings(radius=float(self.radius), voxel_size=voxel, noise=noise, layers=layers,
                                edits=stored_edits(self), well_shaped_triangles=bool(self.well_shaped_triangles))
        lod = LodSettings(rings=rings, max_levels=int(self.max_levels),
                          hysteresis=float(self.hysteresis), transition_cells=bool(self.transition_cells))
        return planet, lod

    @property
    def render_detail_differs(self) -> bool:
        """Whether renders use other detail than the viewport."""
        return ((self.render_voxel_size > 0 and self.render_voxel_size != self.voxel_size)
                or (self.render_rings > 0 and self.render_rings != self.rings))


# A frequency is shown as its inverse, a length: the field at fault is the one the panel shows.
SHOWN_AS = {"frequency": "feature_size", "continent_frequency": "continent_size",
            "warp_frequency": "warp_size", "cave_frequency": "cave_size", "crater_frequency": "crater_size"}


def labelled(message: str) -> str:
    """A core validation message with its field path (noise.amplitude) replaced by the panel's label."""
    def label(match):
        name = SHOWN_AS.get(match.group(2), match.group(2))
        prop = PlanetProperties.bl_rna.properties.get(name)
        return f"'{prop.name}'" if prop is not None else match.group(0)

    return re.sub(r"\b(planet|noise|layers|lod)\.(\w+)", label, message)


def _scene_cache_changed(self, context):
    from .preferences import CACHE_LISTENERS

    for listener in CACHE_LISTENERS:
        listener(self)


def register_properties() -> None:
    bpy.types.Object.planet = bpy.props.PointerProperty(type=PlanetProperties)
    bpy.types.Scene.planet_brush = bpy.props.PointerProperty(type=PlanetBrushSettings)
    bpy.types.Scene.planet_cache_folder = bpy.props.StringProperty(
        name="Cache Folder", description="This scene's chunk cache folder, over the preferences' (on a "
        "render farm, a folder on its shared storage, such as //planet_cache beside the .blend). Empty: "
        "the preferences' folder", subtype="DIR_PATH", default="", options={"PATH_SUPPORTS_BLEND_RELATIVE"},
        update=_scene_cache_changed)


def unregister_properties() -> None:
    del bpy.types.Scene.planet_cache_folder
    del bpy.types.Scene.planet_brush
    del bpy.types.Object.planet

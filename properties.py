"""Planet settings stored on the planet Empty (Object.planet), converted to the pure core's dataclasses."""

from __future__ import annotations

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty

from .core.settings import MAX_OCTAVES, LodSettings, NoiseSettings, PlanetSettings


def _settings_changed(self, context):
    # Live planets re-plan when their settings change; the streamer compares settings hashes.
    from .streaming import live

    live.settings_changed(self.id_data)


class PlanetProperties(bpy.types.PropertyGroup):
    is_planet: BoolProperty(name="Is Planet", default=False, options={"HIDDEN"})
    uid: StringProperty(name="Planet ID", options={"HIDDEN"})

    radius: FloatProperty(
        name="Radius", description="Sea-level radius of the planet: the sphere the terrain rises from",
        default=2000.0, min=1e-3, soft_min=10.0, soft_max=1e7, unit="LENGTH", update=_settings_changed)
    voxel_size: FloatProperty(
        name="Voxel Size", description="Edge of one finest voxel; chunks near the viewer use this size",
        default=8.0, min=1e-4, soft_min=0.1, soft_max=1000.0, unit="LENGTH", update=_settings_changed)

    seed: IntProperty(name="Seed", description="Noise seed: each seed is a different planet",
                      default=0, update=_settings_changed)
    frequency: FloatProperty(
        name="Frequency", description="Cycles per unit of the first noise octave (1 / feature size)",
        default=1.0 / 600.0, min=1e-9, soft_max=1.0, precision=6, update=_settings_changed)
    amplitude: FloatProperty(
        name="Amplitude", description="Height of the tallest terrain above sea level",
        default=160.0, min=0.0, soft_max=1e5, unit="LENGTH", update=_settings_changed)
    octaves: IntProperty(name="Octaves", description="Number of noise layers, each finer than the last",
                         default=6, min=1, max=MAX_OCTAVES, update=_settings_changed)
    lacunarity: FloatProperty(name="Lacunarity", description="Frequency multiplier between octaves",
                              default=2.0, min=1.0, soft_max=4.0, update=_settings_changed)
    persistence: FloatProperty(name="Persistence", description="Amplitude multiplier between octaves",
                               default=0.5, min=1e-3, max=1.0, update=_settings_changed)
    min_height: FloatProperty(
        name="Minimum Height", description="Noise below this fraction stays at sea level (flat plains)",
        default=0.3, min=0.0, max=0.99, subtype="FACTOR", update=_settings_changed)

    rings: IntProperty(name="Rings", description="Half-width of every level's cube, in its chunks: "
                       "more rings keep detail further out (and cost more chunks)",
                       default=8, min=1, max=16, update=_settings_changed)
    max_levels: IntProperty(name="Max Levels", description="Most LOD levels; coarser ones cover the planet",
                            default=16, min=1, max=32, update=_settings_changed)
    hysteresis: FloatProperty(
        name="Hysteresis", description="How far (in chunks) the viewer may move before LOD is re-planned",
        default=0.25, min=0.0, max=0.49, update=_settings_changed)
    viewer: EnumProperty(
        name="Viewer", description="Where LOD is centred",
        items=[("CAMERA", "Scene Camera", "Follow the scene camera (renders, animations)"),
               ("VIEWPORT", "Viewport", "Follow the active 3D viewport's view while live")],
        default="CAMERA", update=_settings_changed)
    live: BoolProperty(name="Live", description="Keep refreshing chunks as the viewer moves",
                       default=False, options={"SKIP_SAVE"})

    def to_settings(self) -> tuple[PlanetSettings, LodSettings]:
        """Frozen, validated settings; raises ValueError naming the field that is wrong."""
        noise = NoiseSettings(seed=int(self.seed), frequency=float(self.frequency),
                              amplitude=float(self.amplitude), octaves=int(self.octaves),
                              lacunarity=float(self.lacunarity), persistence=float(self.persistence),
                              min_height=float(self.min_height))
        planet = PlanetSettings(radius=float(self.radius), voxel_size=float(self.voxel_size), noise=noise)
        lod = LodSettings(rings=int(self.rings), max_levels=int(self.max_levels),
                          hysteresis=float(self.hysteresis))
        return planet, lod


classes = (PlanetProperties,)


def register_properties() -> None:
    bpy.types.Object.planet = bpy.props.PointerProperty(type=PlanetProperties)


def unregister_properties() -> None:
    del bpy.types.Object.planet

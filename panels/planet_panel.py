"""The planet's panels, in the 3D viewport sidebar (tab "Planet") and in the object's properties.

Each panel's content is drawn by one function; panel classes for both places are made from the same
table. Terrain layers are sub-panels with their toggle in the header, as Blender's own on/off features
are. Every panel acts on the planet of the active object, which may be one of its chunks.
"""

import bpy

from ..core.settings import TerrainLayers
from ..gpu.api import backend_status
from ..material import surface as material
from ..operators.bake_planet import CONVERTING
from ..operators.refresh_planet import RUNNING
from ..properties.edits import stored_edits
from ..properties.planet import SHOWN_AS, TOGGLE_LABELS
from ..scene import live
from ..scene.planets import active_planet
from ..scene.sculpt import stroke_summaries

SLOW_CHUNKS = 3000  # plans bigger than this take many seconds on a CPU renderer
LAYERS = TerrainLayers.groups()  # (toggle, its settings) per terrain layer, from the dataclass


def _shown(name: str) -> str:
    """The property the panel shows for a setting: a length for a frequency."""
    return SHOWN_AS.get(name, name)


def draw_planet(layout, obj) -> None:
    props = obj.planet
    row = layout.row(align=True)
    row.menu("PLANET_MT_presets", text="Presets")
    row.operator("planet.preset_add", text="", icon="ADD")
    row.operator("planet.preset_add", text="", icon="REMOVE").remove_active = True
    col = layout.column(align=True)
    col.prop(props, "radius")
    col.prop(props, "voxel_size", text="Voxel Size Viewport")
    col.prop(props, "render_voxel_size", text="Render")
    error = live.settings_error(obj)
    if error:
        layout.label(text=error, icon="ERROR")
    else:
        chunks = live.estimated_chunks(obj)
        if chunks > SLOW_CHUNKS:
            layout.label(text=f"About {chunks:,} chunks: generating will take a while", icon="INFO")
    build = RUNNING.get(props.uid)
    if build is not None:
        _progress(layout, build.fraction, f"Generating {len(build.keys):,} chunks… Esc cancels")
    if props.uid in CONVERTING:
        _progress(layout, CONVERTING[props.uid], "Converting to mesh… Esc cancels")
    if props.converted:
        layout.label(text="Converted to mesh: the live planet is hidden", icon="INFO")
        layout.operator("planet.restore", icon="LOOP_BACK")
    row = layout.row(align=True)
    row.operator("planet.refresh", icon="FILE_REFRESH")
    row.operator("planet.live_toggle", text="Live", icon="PAUSE" if props.live else "PLAY", depress=props.live)
    row.operator("planet.clear", icon="TRASH", text="")
    layout.label(text=live.status_line(obj), icon="ERROR" if live.out_of_date(obj) else "MESH_DATA")
    layout.label(text=backend_status(), icon="INFO")


def _progress(layout, fraction: float, text: str) -> None:
    layout.progress(factor=fraction, type="BAR", text=text)


def draw_noise(layout, obj) -> None:
    col = layout.column(align=True)
    for name in ("seed", "frequency", "amplitude", "octaves", "lacunarity", "persistence", "min_height"):
        col.prop(obj.planet, _shown(name))


def draw_layers(layout, obj) -> None:
    layout.label(text="Each layer below adds to the base noise")


def _layer_drawer(toggle: str, names: tuple[str, ...]):
    def draw(layout, obj):
        col = layout.column(align=True)
        col.active = getattr(obj.planet, toggle)
        for name in names:
            col.prop(obj.planet, _shown(name))

    def draw_header(layout, obj):
        layout.prop(obj.planet, toggle, text="")

    return draw, draw_header


def draw_surface(layout, obj) -> None:
    props = obj.planet
    mat = material.surface_material_if_any(obj)
    if mat is None:
        layout.label(text="Refresh the planet to create its material", icon="INFO")
        return
    nodes = mat.node_tree.nodes
    if material.STYLE in nodes:
        layout.row().prop(props, "surface_style", expand=True)
    if props.surface_style == "BIOMES" and material.STYLE in nodes:
        col = layout.column(align=True)
        for name in ("polar_caps", "snow_line", "moisture", "climate_noise", "beach_width", "shelf_depth"):
            col.prop(props, name)
        col = layout.column(align=True)
        for name in material.BIOME_COLORS:
            col.prop(nodes[name].outputs[0], "default_value", text=name)
        col.prop(nodes[material.ROCK_MIX].inputs[7], "default_value", text="Rock")
    else:
        layout.prop(props, "gradient")
        layout.template_color_ramp(nodes[material.GRADIENT], "color_ramp", expand=True)
        col = layout.column(align=True)
        height = nodes[material.HEIGHT_RANGE]
        col.prop(height.inputs["From Min"], "default_value", text="Gradient Start")
        col.prop(height.inputs["From Max"], "default_value", text="Gradient End")
        col.prop(nodes[material.ROCK_MIX].inputs[7], "default_value", text="Rock Color")
    col = layout.column(align=True)
    col.prop(props, "rock_slope_start")
    col.prop(props, "rock_slope_full")
    if material.STYLE in nodes:
        col = layout.column(align=True)
        col.prop(props, "detail_strength")
        col.prop(props, "detail_size")
        if material.GROUND_DETAIL in nodes:  # materials made before it have none
            col.prop(props, "ground_detail")


def draw_atmosphere(layout, obj) -> None:
    col = layout.column(align=True)
    col.active = obj.planet.atmosphere
    for name in ("atmosphere_style", "atmosphere_thickness", "atmosphere_density", "atmosphere_falloff",
                 "atmosphere_haze", "atmosphere_color"):
        col.prop(obj.planet, name)


def draw_atmosphere_header(layout, obj) -> None:
    layout.prop(obj.planet, "atmosphere", text="")


def draw_clouds(layout, obj) -> None:
    col = layout.column(align=True)
    col.active = obj.planet.clouds
    for name in ("cloud_coverage", "cloud_height", "cloud_scale", "cloud_seed", "cloud_opacity"):
        col.prop(obj.planet, name)


def draw_clouds_header(layout, obj) -> None:
    layout.prop(obj.planet, "clouds", text="")


def draw_ocean(layout, obj) -> None:
    col = layout.column(align=True)
    col.active = obj.planet.ocean
    for name in ("ocean_level", "ocean_color", "ocean_emission"):
        col.prop(obj.planet, name)


def draw_ocean_header(layout, obj) -> None:
    layout.prop(obj.planet, "ocean", text="")


def draw_lod(layout, obj) -> None:
    col = layout.column(align=True)
    col.prop(obj.planet, "viewer")
    col.prop(obj.planet, "rings", text="Rings Viewport")
    col.prop(obj.planet, "render_rings", text="Render")
    col.prop(obj.planet, "max_levels")
    layout.operator("planet.fly_in_camera", icon="CAMERA_DATA")


def draw_advanced(layout, obj) -> None:
    col = layout.column(align=True)
    col.prop(obj.planet, "transition_cells")
    col.prop(obj.planet, "well_shaped_triangles")
    col.prop(obj.planet, "hysteresis")
    layout.prop(bpy.context.scene, "planet_cache_folder", text="Scene Cache Folder")


def draw_edits(layout, obj) -> None:
    brush = bpy.context.scene.planet_brush
    layout.row().prop(brush, "mode", expand=True)
    col = layout.column(align=True)
    col.prop(brush, "shape")
    col.prop(brush, "radius")
    col.prop(brush, "strength")
    col.prop(brush, "blend")
    col.prop(brush, "roughness")
    col.prop(brush, "spacing")
    if not (obj.planet.live and obj.planet.viewer == "VIEWPORT"):
        layout.label(text="Detail follows the scene camera (Live, Viewer: Viewport to sculpt close)", icon="INFO")
    row = layout.row(align=True)
    row.operator("planet.sculpt", text="Sculpt", icon="SCULPTMODE_HLT")
    row.operator("planet.stamp", text="Stamp at Cursor", icon="PIVOT_CURSOR").source = "CURSOR"
    count = len(stored_edits(obj.planet))
    row = layout.row()
    row.label(text=f"{count:,} edits" if count else "No edits yet", icon="MOD_DYNAMICPAINT")
    row.operator("planet.clear_edits", text="", icon="TRASH")
    for line in stroke_summaries(obj):
        layout.label(text=line)


def draw_bake(layout, obj) -> None:
    col = layout.column(align=True)
    col.operator("planet.bake", text="What It Shows…", icon="MESH_ICOSPHERE").source = "SHOWN"
    col.operator("planet.bake", text="Uniform…", icon="MESH_UVSPHERE").source = "UNIFORM"
    col.operator("planet.bake", text="Camera Path…", icon="CAMERA_DATA").source = "CAMERA_PATH"


# (suffix, label, draw, draw_header or None, parent suffix or None, closed by default)
CONTENT = (
    ("", "Voxel Planet", draw_planet, None, None, False),
    ("_noise", "Noise", draw_noise, None, "", False),
    ("_layers", "Terrain Layers", draw_layers, None, "", True),
    *((f"_layer_{toggle}", TOGGLE_LABELS[toggle], *_layer_drawer(toggle, names), "_layers", False)
      for toggle, names in LAYERS),
    ("_surface", "Surface", draw_surface, None, "", False),
    ("_ocean", "Ocean", draw_ocean, draw_ocean_header, "", False),
    ("_atmosphere", "Atmosphere", draw_atmosphere, draw_atmosphere_header, "", True),
    ("_clouds", "Clouds", draw_clouds, draw_clouds_header, "", True),
    ("_lod", "Level of Detail", draw_lod, None, "", False),
    ("_advanced", "Advanced", draw_advanced, None, "_lod", True),
    ("_edits", "Sculpt", draw_edits, None, "", True),
    ("_bake", "Convert to Mesh", draw_bake, None, "", True),
)


def _draws_with(fn):
    def draw(self, context):
        self.layout.use_property_split = True
        self.layout.use_property_decorate = False
        fn(self.layout, active_planet(context))

    return draw


def _header_with(fn):
    return lambda self, context: fn(self.layout, active_planet(context))


def _make(prefix: str, space: str, region: str, extra: dict):
    classes = []
    for suffix, label, draw, draw_header, parent, closed in CONTENT:
        attrs = {
            "bl_idname": f"{prefix}_PT_planet{suffix}",
            "bl_label": label,
            "bl_space_type": space,
            "bl_region_type": region,
            "poll": classmethod(lambda cls, context: active_planet(context) is not None),
            "draw": _draws_with(draw),
            **extra,
        }
        if draw_header is not None:
            attrs["draw_header"] = _header_with(draw_header)
        if parent is not None:
            attrs["bl_parent_id"] = f"{prefix}_PT_planet{parent}"
            attrs["bl_options"] = {"DEFAULT_CLOSED"} if closed else set()
        classes.append(type(attrs["bl_idname"], (bpy.types.Panel,), attrs))
    return classes


class VIEW3D_PT_planet_add(bpy.types.Panel):
    """Shown in the sidebar when no planet is active."""

    bl_label = "Voxel Planet"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Planet"

    @classmethod
    def poll(cls, context):
        return active_planet(context) is None

    def draw(self, context):
        self.layout.operator("planet.add", icon="WORLD")


VIEW3D_PANELS = _make("VIEW3D", "VIEW_3D", "UI", {"bl_category": "Planet"})
OBJECT_PANELS = _make("OBJECT", "PROPERTIES", "WINDOW", {"bl_context": "object"})

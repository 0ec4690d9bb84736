"""The planet's panels, in the 3D viewport sidebar (tab "Planet") and in the object's properties.

Each panel's content is drawn by one function; panel classes for both places are made from it.
"""

import bpy

from ..core.settings import TerrainLayers
from ..gpu.api import backend_status
from ..material import surface as material
from ..operators.refresh_planet import RUNNING
from ..scene import live
from ..scene.planets import active_planet

SLOW_CHUNKS = 3000  # plans bigger than this take many seconds on a CPU renderer


def draw_planet(layout, obj) -> None:
    props = obj.planet
    row = layout.row(align=True)
    row.menu("PLANET_MT_presets", text="Presets")
    row.operator("planet.preset_add", text="", icon="ADD")
    row.operator("planet.preset_add", text="", icon="REMOVE").remove_active = True
    col = layout.column(align=True)
    col.prop(props, "radius")
    col.prop(props, "voxel_size")
    error = live.settings_error(obj)
    if error:
        layout.label(text=error, icon="ERROR")
    else:
        chunks = live.estimated_chunks(obj)
        if chunks > SLOW_CHUNKS:
            layout.label(text=f"About {chunks:,} chunks: generating will take a while", icon="INFO")
    build = RUNNING.get(props.uid)
    if build is not None:
        text = f"Generating {len(build.keys):,} chunks… Esc cancels"
        if hasattr(layout, "progress"):  # Blender 4.0+
            layout.progress(factor=build.fraction, type="BAR", text=text)
        else:
            layout.label(text=text, icon="TIME")
    row = layout.row(align=True)
    row.operator("planet.refresh", icon="FILE_REFRESH")
    row.operator("planet.live_toggle", text="Live", icon="PAUSE" if props.live else "PLAY", depress=props.live)
    row.operator("planet.clear", icon="TRASH", text="")
    layout.label(text=live.status_line(obj), icon="MESH_DATA")
    layout.label(text=backend_status(), icon="INFO")


def draw_noise(layout, obj) -> None:
    col = layout.column(align=True)
    for name in ("seed", "frequency", "amplitude", "octaves", "lacunarity", "persistence", "min_height"):
        col.prop(obj.planet, name)


LAYERS = TerrainLayers.groups()  # (toggle, its settings) per terrain layer, from the dataclass


def draw_layers(layout, obj) -> None:
    for toggle, names in LAYERS:
        box = layout.box()
        box.prop(obj.planet, toggle)
        col = box.column(align=True)
        col.active = getattr(obj.planet, toggle)
        for name in names:
            col.prop(obj.planet, name)


def draw_gradient(layout, obj) -> None:
    props = obj.planet
    mat = material.surface_material_if_any(obj)
    layout.prop(props, "gradient")
    if mat is None:
        layout.label(text="Refresh the planet to create its material", icon="INFO")
    else:
        nodes = mat.node_tree.nodes
        layout.template_color_ramp(nodes[material.GRADIENT], "color_ramp", expand=True)
        col = layout.column(align=True)
        height = nodes[material.HEIGHT_RANGE]
        col.prop(height.inputs["From Min"], "default_value", text="Gradient Start")
        col.prop(height.inputs["From Max"], "default_value", text="Gradient End")
        slope = nodes[material.SLOPE_RANGE]
        col.prop(slope.inputs["From Min"], "default_value", text="Rock From Slope")
        col.prop(slope.inputs["From Max"], "default_value", text="All Rock At")
        col.prop(nodes[material.ROCK_MIX].inputs[7], "default_value", text="Rock")
    box = layout.box()
    box.prop(props, "ocean")
    col = box.column(align=True)
    col.active = props.ocean
    for name in ("ocean_level", "ocean_color", "ocean_emission"):
        col.prop(props, name)


def draw_lod(layout, obj) -> None:
    col = layout.column(align=True)
    for name in ("viewer", "rings", "max_levels", "hysteresis", "transition_cells"):
        col.prop(obj.planet, name)


def draw_bake(layout, obj) -> None:
    if obj.planet.converted:
        layout.label(text="Converted: the live planet is hidden", icon="INFO")
        layout.operator("planet.restore", icon="LOOP_BACK")
    col = layout.column(align=True)
    col.operator("planet.bake", text="What It Shows…", icon="MESH_ICOSPHERE").source = "SHOWN"
    col.operator("planet.bake", text="Uniform…", icon="MESH_UVSPHERE").source = "UNIFORM"
    col.operator("planet.bake", text="Camera Path…", icon="CAMERA_DATA").source = "CAMERA_PATH"


CONTENT = (  # (suffix, label, draw)
    ("", "Voxel Planet", draw_planet),
    ("_noise", "Noise", draw_noise),
    ("_layers", "Terrain Layers", draw_layers),
    ("_gradient", "Gradient", draw_gradient),
    ("_lod", "Level of Detail", draw_lod),
    ("_bake", "Convert to Mesh", draw_bake),
)


def _make(prefix: str, space: str, region: str, extra: dict):
    classes = []
    for suffix, label, draw in CONTENT:
        attrs = {
            "bl_idname": f"{prefix}_PT_planet{suffix}",
            "bl_label": label,
            "bl_space_type": space,
            "bl_region_type": region,
            "poll": classmethod(lambda cls, context: active_planet(context) is not None),
            "draw": (lambda draw_fn: lambda self, context: draw_fn(self.layout, active_planet(context)))(draw),
            **extra,
        }
        if suffix:
            attrs["bl_parent_id"] = f"{prefix}_PT_planet"
            attrs["bl_options"] = {"DEFAULT_CLOSED"} if suffix in ("_layers", "_bake") else set()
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

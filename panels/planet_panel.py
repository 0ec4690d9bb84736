import bpy

from ..gpu.api import backend_status
from ..streaming import live
from ..streaming.refresh import is_planet


class _PlanetPanel:
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Planet"

    @classmethod
    def poll(cls, context):
        return is_planet(context.active_object)


class VIEW3D_PT_planet(_PlanetPanel, bpy.types.Panel):
    bl_label = "Voxel Planet"

    @classmethod
    def poll(cls, context):
        return True

    def draw(self, context):
        layout = self.layout
        obj = context.active_object
        if not is_planet(obj):
            layout.operator("planet.add", icon="WORLD")
            return
        props = obj.planet
        col = layout.column(align=True)
        col.prop(props, "radius")
        col.prop(props, "voxel_size")
        error = live.settings_error(obj)
        if error:
            layout.label(text=error, icon="ERROR")
        row = layout.row(align=True)
        row.operator("planet.refresh", icon="FILE_REFRESH")
        row.operator("planet.live_toggle", text="Live", icon="PLAY" if not props.live else "PAUSE",
                     depress=props.live)
        row.operator("planet.clear", icon="TRASH", text="")
        layout.label(text=live.status_line(obj), icon="MESH_DATA")
        layout.label(text=backend_status(), icon="INFO")


class VIEW3D_PT_planet_noise(_PlanetPanel, bpy.types.Panel):
    bl_label = "Noise"
    bl_parent_id = "VIEW3D_PT_planet"

    def draw(self, context):
        props = context.active_object.planet
        col = self.layout.column(align=True)
        for name in ("seed", "frequency", "amplitude", "octaves", "lacunarity", "persistence", "min_height"):
            col.prop(props, name)


class VIEW3D_PT_planet_lod(_PlanetPanel, bpy.types.Panel):
    bl_label = "Level of Detail"
    bl_parent_id = "VIEW3D_PT_planet"

    def draw(self, context):
        props = context.active_object.planet
        col = self.layout.column(align=True)
        for name in ("viewer", "rings", "max_levels", "hysteresis"):
            col.prop(props, name)


class VIEW3D_PT_planet_layers(_PlanetPanel, bpy.types.Panel):
    bl_label = "Terrain Layers"
    bl_parent_id = "VIEW3D_PT_planet"
    bl_options = {"DEFAULT_CLOSED"}

    LAYERS = (
        ("continents", ("continent_seed", "continent_frequency", "continent_threshold", "ocean_depth")),
        ("ridges", ("ridge_height",)),
        ("warp", ("warp_seed", "warp_frequency", "warp_amplitude")),
        ("terraces", ("terrace_step", "terrace_sharpness")),
        ("caves", ("cave_seed", "cave_frequency", "cave_thickness", "cave_depth_min", "cave_depth_max")),
    )

    def draw(self, context):
        props = context.active_object.planet
        for toggle, names in self.LAYERS:
            box = self.layout.box()
            box.prop(props, toggle)
            col = box.column(align=True)
            col.active = getattr(props, toggle)
            for name in names:
                col.prop(props, name)

"""Planet presets through Blender's preset system: a menu of preset scripts and an add/remove operator,
so users save their own next to the shipped ones (Earth-like, Moon, Ice world, Desert, Lava)."""

import shutil
from pathlib import Path

import bpy
from bl_operators.presets import AddPresetBase

from ..properties.planet import PRESET_PROPERTIES
from ..scene.planets import has_planet

PRESET_SUBDIR = "voxel_planets"
SHIPPED = Path(__file__).resolve().parent.parent / "presets" / "planet"


class PLANET_MT_presets(bpy.types.Menu):
    bl_label = "Planet Presets"
    preset_subdir = PRESET_SUBDIR
    preset_operator = "script.execute_preset"
    draw = bpy.types.Menu.draw_preset


class PLANET_OT_preset_add(AddPresetBase, bpy.types.Operator):
    """Save the active planet's settings as a preset, or remove one"""

    bl_idname = "planet.preset_add"
    bl_label = "Add Planet Preset"
    preset_menu = "PLANET_MT_presets"
    preset_subdir = PRESET_SUBDIR
    # The active object may be one of the planet's chunks (scene/planets.py resolves it the same way).
    preset_defines = ["obj = bpy.context.active_object",
                      "planet = (obj if obj.planet.is_planet else obj.parent).planet"]
    preset_values = [f"planet.{name}" for name in PRESET_PROPERTIES]

    @classmethod
    def poll(cls, context):
        return has_planet(cls, context)


def install_shipped_presets() -> None:
    """Copy the shipped presets into the user's preset folder, never over a file the user has there."""
    target = Path(bpy.utils.user_resource("SCRIPTS", path=f"presets/{PRESET_SUBDIR}", create=True))
    for preset in SHIPPED.glob("*.py"):
        if not (target / preset.name).exists():
            shutil.copyfile(preset, target / preset.name)

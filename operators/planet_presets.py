"""Planet presets: a menu of preset scripts and an add/remove operator, so artists save their own next
to the shipped ones (Earth-like, Moon, Ice world, Desert, Lava). Presets live in the extension's own
user directory (bpy.utils.extension_path_user), never in the working directory or Blender's scripts.

A preset is a Blender preset script: plain property assignments on the planet of the active object
(the active object may be one of its chunks), the look last, so it restores the artist's ramp edits."""

import shutil
from pathlib import Path

import bpy
from bpy.props import BoolProperty, StringProperty

from ..properties.planet import PRESET_PROPERTIES
from ..scene.planets import active_planet, has_planet

ADDON = __package__.rsplit(".", 1)[0]  # the extension's module, which owns the user directory
SHIPPED = Path(__file__).resolve().parent.parent / "presets" / "planet"
HEADER = ("import bpy\n"
          "obj = bpy.context.active_object\n"
          "planet = (obj if obj.planet.is_planet else obj.parent).planet\n\n")


def presets_dir() -> Path:
    """Where presets are kept (created on first use)."""
    return Path(bpy.utils.extension_path_user(ADDON, path="presets", create=True))


def preset_path(name: str) -> Path:
    """The file of the preset the menu shows as `name` (an existing one, else where a new one goes)."""
    for path in presets_dir().glob("*.py"):
        if name in (path.stem, bpy.path.display_name(path.name, title_case=False)):
            return path
    return presets_dir() / f"{bpy.path.display_name_to_filepath(name)}.py"


class PLANET_MT_presets(bpy.types.Menu):
    bl_label = "Planet Presets"
    preset_operator = "script.execute_preset"

    def draw(self, context):
        self.path_menu([str(presets_dir())], self.preset_operator,
                       props_default={"menu_idname": self.bl_idname},
                       filter_ext=lambda ext: ext.lower() == ".py")


class PLANET_OT_preset_add(bpy.types.Operator):
    """Save the planet's settings and look as a preset, or remove the preset chosen last"""

    bl_idname = "planet.preset_add"
    bl_label = "Add Planet Preset"
    bl_options = {"REGISTER", "INTERNAL"}

    name: StringProperty(name="Name", description="Name of the preset", default="My Planet",
                         options={"SKIP_SAVE"})
    remove_active: BoolProperty(name="Remove", description="Remove the preset chosen last from the menu",
                                default=False, options={"HIDDEN", "SKIP_SAVE"})

    @classmethod
    def poll(cls, context):
        return has_planet(cls, context)

    def invoke(self, context, event):
        if self.remove_active:
            return self.execute(context)
        return context.window_manager.invoke_props_dialog(self)

    def execute(self, context):
        if self.remove_active:
            path = preset_path(PLANET_MT_presets.bl_label)
            if not path.is_file():
                self.report({"ERROR"}, "Choose the preset to remove from the menu first")
                return {"CANCELLED"}
            path.unlink()
            PLANET_MT_presets.bl_label = "Planet Presets"
            return {"FINISHED"}
        name = self.name.strip()
        if not name:
            self.report({"ERROR"}, "'Name' is empty: give the preset a name")
            return {"CANCELLED"}
        props = active_planet(context).planet
        lines = [f"planet.{prop} = {_literal(getattr(props, prop))}" for prop in PRESET_PROPERTIES]
        preset_path(name).write_text(HEADER + "\n".join(lines) + "\n")
        PLANET_MT_presets.bl_label = name
        self.report({"INFO"}, f"Saved preset '{name}'")
        return {"FINISHED"}


def _literal(value) -> str:
    """A property value as Python source (colors and vectors as tuples)."""
    if isinstance(value, str):
        return repr(value)
    if hasattr(value, "__len__"):
        return repr(tuple(round(float(v), 6) for v in value))
    return repr(value)


def install_shipped_presets() -> None:
    """Copy the shipped presets into the presets folder, never over a file the artist has there."""
    target = presets_dir()
    for preset in SHIPPED.glob("*.py"):
        if not (target / preset.name).exists():
            shutil.copyfile(preset, target / preset.name)

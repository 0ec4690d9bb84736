"""The add-on's preferences: which generator backend to use, and how big its batches are."""

from __future__ import annotations

import bpy
from bpy.props import EnumProperty, FloatProperty, IntProperty

from ..gpu import api
from ..gpu.generator_settings import GeneratorSettings

ADDON = __package__.rsplit(".", 1)[0]  # the extension's module: preferences are registered under it
DEFAULTS = GeneratorSettings()


def _changed(self, context):
    apply(self)


def apply(prefs) -> None:
    """Hand the preferences to the generator (a running one restarts with them at its next job)."""
    try:
        generator = GeneratorSettings(batch_chunks=int(prefs.batch_chunks), memory_cap_mb=float(prefs.memory_cap_mb))
    except ValueError as exc:
        print(f"Voxel Planets: preferences not applied: {exc}")
        return
    api.configure(prefs.backend.lower(), generator)


class VoxelPlanetsPreferences(bpy.types.AddonPreferences):
    bl_idname = ADDON

    backend: EnumProperty(
        name="Generator", description="Where chunks are generated",
        items=[("AUTO", "Automatic", "The GPU through OpenGL 4.3 compute where it exists, else through WebGPU "
                "(Metal on macOS, Vulkan or Direct3D 12 elsewhere), else the CPU"),
               ("GPU", "GPU", "The GPU only, through OpenGL or WebGPU: report an error where neither works"),
               ("OPENGL", "OpenGL", "OpenGL 4.3 compute only (Linux and Windows)"),
               ("WGPU", "WebGPU", "WebGPU through wgpu only: Metal, Vulkan or Direct3D 12 (identical results)"),
               ("CPU", "CPU", "The numpy backend on every CPU core (slower; identical results)")],
        default="AUTO", update=_changed)
    batch_chunks: IntProperty(
        name="Batch Size", description="Chunks generated per GPU dispatch: larger batches cost fewer "
        "syncs but hold more memory", default=DEFAULTS.batch_chunks, min=1, max=1024, soft_min=8,
        soft_max=256, update=_changed)
    memory_cap_mb: FloatProperty(
        name="GPU Memory Cap", description="Most GPU memory one batch may take, in megabytes",
        default=DEFAULTS.memory_cap_mb, min=16.0, soft_min=128.0, soft_max=8192.0, update=_changed)

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.prop(self, "backend")
        layout.prop(self, "batch_chunks")
        layout.prop(self, "memory_cap_mb")
        layout.label(text=api.backend_status(), icon="INFO")


def preferences():
    """The add-on's preferences, or None where they are not registered (the pure API, tests)."""
    addon = bpy.context.preferences.addons.get(ADDON)
    return addon.preferences if addon is not None else None

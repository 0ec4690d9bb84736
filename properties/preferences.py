"""The add-on's preferences: which generator backend to use, how big its batches are, and the disk
cache of generated chunks (where, how big)."""

from __future__ import annotations

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty

from ..gpu import api
from ..gpu.chunk_cache import DEFAULT_CAP_BYTES
from ..gpu.generator_settings import GeneratorSettings

ADDON = __package__.rsplit(".", 1)[0]  # the extension's module: preferences are registered under it
DEFAULTS = GeneratorSettings()


def _changed(self, context):
    apply(self)


def _cache_changed(self, context):
    # The cache's folder is the scene's choice where it makes one: the scene layer resolves it.
    for listener in CACHE_LISTENERS:
        listener(context.scene)


# Who applies a change of the cache settings (scene/disk_cache.py adds it): the preferences sit below the
# scene layer and call it only through this list.
CACHE_LISTENERS: list = []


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

    use_disk_cache: BoolProperty(
        name="Disk Cache", description="Keep generated chunks on disk and read them back instead of "
        "generating them again: later frames, renders and other Blender processes sharing the folder (a "
        "render farm's workers) reuse them", default=True, update=_cache_changed)
    cache_folder: StringProperty(
        name="Cache Folder", description="Where the chunk cache lives (empty: the extension's own folder "
        "in the user's Blender directory). A scene's own Cache Folder, if set, takes its place",
        subtype="DIR_PATH", default="", update=_cache_changed)
    cache_size_gb: FloatProperty(
        name="Cache Size", description="Most disk space the chunk cache takes, in gigabytes: the least "
        "recently used chunks go first", default=DEFAULT_CAP_BYTES / 2**30, min=0.01, soft_max=64.0,
        update=_cache_changed)

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.prop(self, "backend")
        layout.prop(self, "batch_chunks")
        layout.prop(self, "memory_cap_mb")
        layout.label(text=api.backend_status(), icon="INFO")
        layout.separator()
        layout.prop(self, "use_disk_cache")
        col = layout.column()
        col.active = self.use_disk_cache
        col.prop(self, "cache_folder")
        col.prop(self, "cache_size_gb")
        cache = api.shared_cache()
        row = col.row()
        row.label(text=cache_status(cache), icon="ERROR" if cache is not None and cache.problem else "DISK_DRIVE")
        row.operator("planet.clear_cache", text="Clear Cache", icon="TRASH")


def preferences():
    """The add-on's preferences, or None where they are not registered (the pure API, tests)."""
    addon = bpy.context.preferences.addons.get(ADDON)
    return addon.preferences if addon is not None else None


def cache_status(cache) -> str:
    """One line on the cache in use: its folder and size, or why it writes nothing."""
    if cache is None:
        return "Disk cache off"
    if cache.problem:
        return cache.problem
    return f"{cache.size_bytes() / 2**20:,.1f} MB in {cache.folder}"

"""Which disk cache of chunk meshes the generator uses (gpu/chunk_cache.py): the scene's own Cache
Folder where it sets one (a render farm's shared storage, saved in the .blend), else the
preferences', else the extension's folder in the user's Blender directory; none where the
preferences turn it off. Applied at start-up, after a file loads, before a render, and when one of
these settings changes."""

from __future__ import annotations

import tempfile
from pathlib import Path

import bpy

from ..gpu import api
from ..gpu.chunk_cache import DEFAULT_CAP_BYTES, ChunkCache
from ..properties.preferences import ADDON, preferences


def default_folder() -> Path:
    """The extension's own cache folder in the user's Blender directory."""
    try:
        return Path(bpy.utils.extension_path_user(ADDON, path="chunk_cache", create=True))
    except (ValueError, OSError):  # not installed as an extension (a script that loads the source)
        return Path(tempfile.gettempdir()) / "voxel_planets_chunk_cache"


def cache_folder(scene) -> Path:
    """The folder the scene's chunks are kept in."""
    prefs = preferences()
    for chosen in (getattr(scene, "planet_cache_folder", ""), prefs.cache_folder if prefs is not None else ""):
        if not chosen:
            continue
        if chosen.startswith("//") and not _blend_path():
            continue  # relative to a .blend not saved yet: nowhere to resolve it
        return Path(bpy.path.abspath(chosen))
    return default_folder()


def _blend_path() -> str:
    try:
        return bpy.data.filepath
    except AttributeError:  # bpy.data is out of reach while the extension registers
        return ""


def apply_disk_cache(scene=None):
    """Point the generator at the scene's cache (or none); returns the ChunkCache in use, or None."""
    prefs = preferences()
    if prefs is not None and not prefs.use_disk_cache:
        api.configure_cache(None)
        return None
    scene = scene if scene is not None else getattr(bpy.context, "scene", None)  # none while registering
    folder = cache_folder(scene)
    cap = int(prefs.cache_size_gb * 2**30) if prefs is not None else DEFAULT_CAP_BYTES
    current = api.shared_cache()
    if current is not None and current.folder == folder and current.cap_bytes == cap:
        return current
    cache = ChunkCache(folder, cap)
    api.configure_cache(cache)
    return cache

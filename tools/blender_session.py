"""Start the bpy module with a throwaway user directory and the extension installed from its zip,
exactly as Blender's "Install from Disk" does. Used by the demo and the Blender-side benchmarks; a script
that used it ends normally, as any Python script does."""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MODULE = "bl_ext.user_default.voxel_planets"


def start(user_dir: Path, build: bool = True, disk_cache: bool = False):
    """Returns the installed extension's module. Must run before anything imports bpy.
    disk_cache: keep the extension's disk cache of chunks on (an artist's default); off, what a
    benchmark of generation needs (every chunk it asks for is made)."""
    if "bpy" in sys.modules:
        raise RuntimeError("bpy is already imported: Blender has read its user paths")
    shutil.rmtree(user_dir, ignore_errors=True)
    os.environ["BLENDER_USER_RESOURCES"] = str(user_dir)
    sys.path.insert(0, str(ROOT))
    from tools.build_extension import DIST
    from tools.build_extension import build as build_zips

    zips = build_zips() if build else sorted(DIST.glob("*linux_x64.zip"))
    import bpy  # noqa: I001 - bpy first: it puts addon_utils on sys.path

    import addon_utils

    bpy.context.preferences.system.use_online_access = False
    bpy.context.preferences.use_preferences_save = False
    linux = next(z for z in zips if "linux_x64" in z.name)
    bpy.ops.extensions.package_install_files(filepath=str(linux), repo="user_default", enable_on_install=True)
    if not all(addon_utils.check(MODULE)):
        raise SystemExit(f"the extension did not install/enable from {linux}")
    bpy.context.preferences.addons[MODULE].preferences.use_disk_cache = disk_cache
    return sys.modules[MODULE], linux

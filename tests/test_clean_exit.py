"""A Blender session with the extension ends as any Blender session does: a fresh process on this
Blender installs the zip, adds a planet in the factory scene, refreshes, converts, sculpts, disables and
re-enables the extension, then ends normally, with status 0 (what a render farm's Worker judges a task
by), also after a long build has frozen the heap. Nothing ends the process early."""

import os
import subprocess
import sys

import pytest

SESSION = """
import sys
import bpy, addon_utils
prefs = bpy.context.preferences
prefs.system.use_online_access = False
prefs.use_preferences_save = False
module = "bl_ext.user_default.voxel_planets"
assert bpy.ops.extensions.package_install_files(filepath={zip!r}, repo="user_default",
                                                enable_on_install=True) == {{"FINISHED"}}
assert all(addon_utils.check(module)), "not enabled"
bpy.ops.wm.read_homefile(use_factory_startup=True)
assert bpy.ops.planet.add(radius=300.0, generate=False) == {{"FINISHED"}}
planet = bpy.context.active_object
planet.planet.voxel_size, planet.planet.rings = 8.0, 2
assert bpy.ops.planet.refresh() == {{"FINISHED"}}
assert bpy.ops.planet.bake(source="SHOWN") == {{"FINISHED"}}
assert bpy.ops.planet.restore() == {{"FINISHED"}}
assert bpy.ops.planet.stamp(source="POINT", location=(0.0, 0.0, 300.0), radius=30.0) == {{"FINISHED"}}
assert bpy.ops.planet.refresh() == {{"FINISHED"}}
# What a long build does (schedule/heap.py): collect and freeze the heap. Frozen objects outlive the
# interpreter's last collection, and bpy 4.5 waited for ever at exit then.
assert sys.modules[module + ".schedule.heap"].settle() > 0.0
addon_utils.disable(module, default_set=True)
addon_utils.enable(module, default_set=True)
assert all(addon_utils.check(module)), "not enabled again"
print("SESSION DONE", bpy.app.version_string, flush=True)
"""


@pytest.mark.subprocess
@pytest.mark.skipif("bpy" in sys.modules and bool(getattr(sys.modules["bpy"].app, "binary_path", "")),
                    reason="needs a plain Python with the bpy module to start a fresh process")
def test_a_session_with_the_extension_exits_with_status_0(zips, tmp_path):
    linux = next(z for z in zips if "linux_x64" in z.name)
    env = dict(os.environ, BLENDER_USER_RESOURCES=str(tmp_path / "user"), PYTHONNOUSERSITE="1")
    env.pop("PYTHONPATH", None)
    out = subprocess.run([sys.executable, "-c", SESSION.format(zip=str(linux))], capture_output=True, text=True,
                         timeout=300, env=env, cwd=tmp_path)
    assert "SESSION DONE" in out.stdout, out.stdout[-2000:] + out.stderr[-3000:]
    assert out.returncode == 0, f"exit status {out.returncode}: {out.stderr[-3000:]}"

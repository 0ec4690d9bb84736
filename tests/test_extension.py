"""The extension as a user meets it: built zips validate, install from disk, register cleanly."""

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def test_one_zip_per_platform_and_no_dev_files(zips):
    names = {z.name for z in zips}
    assert {f"voxel_planets-0.1.0-{p}.zip" for p in ("linux_x64", "windows_x64", "macos_arm64", "macos_x64")} \
        == names
    with zipfile.ZipFile(next(z for z in zips if "linux" in z.name)) as zf:
        files = zf.namelist()
    assert "blender_manifest.toml" in files and "__init__.py" in files
    assert "gpu/shaders/density.comp" in files
    assert not [f for f in files if f.startswith(("tests/", "benchmarks/", "tools/", ".venv/", "out/"))]
    assert not any("numpy" in f for f in files if f.startswith("wheels/"))
    for z in zips:  # every platform: both Pythons' compiled wheels, and wgpu with what it loads through
        with zipfile.ZipFile(z) as zf:
            wheels = [f.split("/")[1] for f in zf.namelist() if f.startswith("wheels/")]
        names = {(w.split("-")[0], w.split("-")[2]) for w in wheels}
        for package in ("moderngl", "glcontext", "xatlas", "cffi"):
            assert {(package, "cp311"), (package, "cp313")} <= names, (z.name, package)
        assert {("wgpu", "py3"), ("pycparser", "py3")} <= names, z.name
        assert {n for n, _ in names} == {"moderngl", "glcontext", "xatlas", "cffi", "wgpu", "pycparser"}
        assert z.stat().st_size < 8_000_000  # the README states the zips' size


def test_installed_extension_registers_operators_and_panels(installed, bpy_session):
    bpy = bpy_session
    for op in ("add", "refresh", "clear"):
        assert hasattr(bpy.ops.planet, op) and getattr(bpy.ops.planet, op).get_rna_type()
    for panel in ("VIEW3D_PT_planet", "VIEW3D_PT_planet_noise", "VIEW3D_PT_planet_lod"):
        assert getattr(bpy.types, panel).is_registered
    assert hasattr(bpy.types.Object, "planet")


@pytest.mark.skipif("bpy" in sys.modules and bool(getattr(sys.modules["bpy"].app, "binary_path", "")),
                    reason="needs a plain Python with the bpy module to start a fresh process")
@pytest.mark.subprocess
def test_bundled_moderngl_creates_an_egl_context(installed):
    """In a fresh process with nothing but bpy and the installed extension, moderngl comes from the
    extension's bundled wheel and gives an EGL context with compute shaders."""
    code = f"""
import bpy, sys
import addon_utils
addon_utils.enable({installed.__name__!r}, default_set=True)
import moderngl
ctx = moderngl.create_context(standalone=True, backend="egl", require=430)
print(moderngl.__file__, ctx.version_code, moderngl.__version__, flush=True)
ctx.release()
"""
    env = dict(os.environ, PYTHONNOUSERSITE="1")
    env.pop("PYTHONPATH", None)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=env)
    assert out.returncode == 0, out.stderr[-2000:]
    path, version_code, version = out.stdout.split()[-3:]
    extensions = Path(os.environ.get("BLENDER_USER_RESOURCES", "/nonexistent")) / "extensions"
    assert Path(path).resolve().is_relative_to(extensions.resolve()), path
    assert int(version_code) >= 430 and version == "5.13.0"


@pytest.mark.skipif("bpy" in sys.modules and bool(getattr(sys.modules["bpy"].app, "binary_path", "")),
                    reason="needs a plain Python with the bpy module to start a fresh process")
@pytest.mark.subprocess
def test_bundled_wgpu_finds_an_adapter_and_runs_a_compute_pass(installed):
    """In a fresh process with bpy and the installed extension, wgpu (and cffi, pycparser) come from the
    extension's bundled wheels, find a WebGPU adapter (lavapipe's Vulkan here) and run the backend: the
    triangles the CPU makes."""
    code = f"""
import bpy, importlib, os, sys
import addon_utils
addon_utils.enable({installed.__name__!r}, default_set=True)
import wgpu, cffi
backend = importlib.import_module({installed.__name__!r} + ".gpu.wgpu_backend").WgpuBackend()
keys = [(0, x, 0, 0) for x in range(-3, 3)]
settings = importlib.import_module({installed.__name__!r} + ".core.settings").PlanetSettings(radius=40.0)
meshes = backend.generate(keys, settings)
cpu = importlib.import_module({installed.__name__!r} + ".gpu.reference").ReferenceBackend().generate(keys, settings)
counts = [sum(m.triangle_count for m in ms) for ms in (meshes, cpu)]
print(wgpu.__file__, cffi.__file__, *counts, "|", backend.name, flush=True)
backend.close()
"""
    env = dict(os.environ, PYTHONNOUSERSITE="1")
    env.pop("PYTHONPATH", None)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=180, env=env)
    assert out.returncode == 0, out.stderr[-2000:]
    line = out.stdout.strip().splitlines()[-1]
    paths, name = line.split(" | ")
    wgpu_path, cffi_path, triangles, cpu_triangles = paths.split()
    extensions = (Path(os.environ.get("BLENDER_USER_RESOURCES", "/nonexistent")) / "extensions").resolve()
    assert Path(wgpu_path).resolve().is_relative_to(extensions) and Path(cffi_path).resolve().is_relative_to(extensions)
    assert int(triangles) == int(cpu_triangles) > 50 and name.split(", ")[0] in ("Vulkan", "Metal", "D3D12"), line


def _our_handlers(bpy):
    """(handler list, function name) of every handler function that comes from this extension."""
    found = []
    for name in dir(bpy.app.handlers):
        handlers = getattr(bpy.app.handlers, name)
        if not name.startswith("_") and isinstance(handlers, list):
            found += [(name, fn.__name__) for fn in handlers if "voxel_planets" in getattr(fn, "__module__", "")]
    return sorted(found)


def test_register_unregister_register_leaves_nothing_behind(installed, bpy_session):
    import addon_utils

    bpy = bpy_session
    module = installed.__name__
    registered = _our_handlers(bpy)
    assert ("render_pre", "on_render_pre") in registered and len(registered) == len(set(registered))
    bpy.ops.wm.read_homefile(use_empty=True)
    bpy.ops.planet.add(radius=300.0, generate=True)  # starts the GPU worker thread
    live = sys.modules[f"{module}.scene.live"]
    api = sys.modules[f"{module}.gpu.api"]
    threads = [w._thread for w in api._shared.values()]
    assert threads and all(t.is_alive() for t in threads)

    addon_utils.disable(module, default_set=True)
    assert not hasattr(bpy.types, "VIEW3D_PT_planet")
    assert not _op_registered(bpy, "PLANET_OT_add")
    assert not hasattr(bpy.types.Object, "planet")
    assert not any(t.is_alive() for t in threads)
    assert _our_handlers(bpy) == []
    assert not bpy.app.timers.is_registered(live.tick)

    addon_utils.enable(module, default_set=True)
    assert bpy.types.VIEW3D_PT_planet.is_registered
    assert _op_registered(bpy, "PLANET_OT_add")
    assert _our_handlers(bpy) == registered


def _op_registered(bpy, idname):
    return hasattr(bpy.types, idname)

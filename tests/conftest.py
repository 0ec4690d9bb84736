"""Hermetic harness: a throwaway Blender user/extensions directory per run, a fresh empty homefile per
test, no network. Works on the bpy module (pytest) and inside a real `blender -b` (run_in_blender.py).
"""

import os
import shutil
import sys
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))
from tools import repo_package  # noqa: E402

IN_REAL_BLENDER = "bpy" in sys.modules  # run_in_blender.py imports us from inside Blender
if not IN_REAL_BLENDER:
    # Must happen before bpy is imported: Blender reads its user paths once, at start-up.
    _USER_DIR = tempfile.mkdtemp(prefix="voxel-planets-user-")
    os.environ["BLENDER_USER_RESOURCES"] = _USER_DIR
    for var in ("BLENDER_USER_CONFIG", "BLENDER_USER_SCRIPTS", "BLENDER_USER_DATAFILES",
                "BLENDER_USER_EXTENSIONS"):
        os.environ.pop(var, None)

repo_package.load(offline=True)  # tools/test.sh fetched the wheels: the tests use no network
EXTENSION_ID = "voxel_planets"
MODULE = f"bl_ext.user_default.{EXTENSION_ID}"


# Fixtures that put Blender in the test: a test that uses none of them (nor the `blender` mark, for one
# that starts Blender in a process of its own) is pure, and gives the same result on every Blender.
BLENDER_FIXTURES = {"bpy_session", "installed", "scene", "factory_scene", "zips"}


def pytest_collection_modifyitems(config, items):
    """Mark the pure tests `pure`; with VOXEL_PLANETS_SKIP_PURE set (tools/test.sh, on its second
    Blender) leave them out, and the `once` tests too, since the first Blender's run has run them."""
    pure = [item for item in items
            if not BLENDER_FIXTURES & set(getattr(item, "fixturenames", ())) and not item.get_closest_marker("blender")]
    for item in pure:
        item.add_marker(pytest.mark.pure)
    pure += [item for item in items if item.get_closest_marker("once") and item not in pure]
    if os.environ.get("VOXEL_PLANETS_SKIP_PURE") and not IN_REAL_BLENDER:
        keep = set(map(id, pure))
        config.hook.pytest_deselected(items=pure)
        items[:] = [item for item in items if id(item) not in keep]


def pytest_sessionfinish(session, exitstatus):
    if not IN_REAL_BLENDER:
        shutil.rmtree(os.environ["BLENDER_USER_RESOURCES"], ignore_errors=True)


@pytest.fixture(scope="session")
def bpy_session():
    import bpy

    prefs = bpy.context.preferences
    prefs.system.use_online_access = False  # no network, ever
    prefs.use_preferences_save = False  # never write the user's preferences
    if IN_REAL_BLENDER:
        # A real Blender has the user's own directories: install into a temporary repository instead.
        repo_dir = tempfile.mkdtemp(prefix="voxel-planets-repo-")
        repo = prefs.extensions.repos.new(name="voxel_planets_test", module="voxel_planets_test",
                                          custom_directory=repo_dir, source="USER")
        bpy.voxel_planets_test_repo = repo.module
    return bpy


@pytest.fixture(scope="session")
def zips():
    """The extension's zips: those tools/test.sh built for the whole run (VOXEL_PLANETS_ZIPS_BUILT), else
    built now, offline."""
    from tools.build_extension import DIST, build

    if os.environ.get("VOXEL_PLANETS_ZIPS_BUILT"):
        built = sorted(DIST.glob("voxel_planets-*.zip"), key=lambda z: "linux_x64" not in z.name)
        assert built, f"VOXEL_PLANETS_ZIPS_BUILT is set but {DIST} holds no zip"
        return built
    return build(offline=True)


@pytest.fixture(scope="session")
def installed(bpy_session, zips):
    """The linux-x64 zip installed exactly as Edit > Preferences > Install from Disk does."""
    import addon_utils

    bpy = bpy_session
    repo = getattr(bpy, "voxel_planets_test_repo", "user_default")
    module = f"bl_ext.{repo}.{EXTENSION_ID}"
    linux = next(z for z in zips if "linux_x64" in z.name)
    result = bpy.ops.extensions.package_install_files(filepath=str(linux), repo=repo, enable_on_install=True)
    assert result == {"FINISHED"}
    loaded_default, loaded_state = addon_utils.check(module)
    assert loaded_default and loaded_state, f"{module} was not enabled by the install (refused?)"
    disk_cache_off(bpy, module)
    return sys.modules[module]


def disk_cache_off(bpy, module) -> None:
    """The disk cache off unless a test turns it on (test_disk_cache.py): chunks an earlier test made
    would change what a test measures of generation. Again for each test: re-enabling the extension
    (some tests do) gives it fresh preferences, with the cache on."""
    addon = bpy.context.preferences.addons.get(module)
    if addon is not None and addon.preferences.use_disk_cache:
        addon.preferences.use_disk_cache = False


@pytest.fixture
def scene(installed, bpy_session):
    """A fresh, empty scene with the extension still enabled (read_factory_settings would disable it)."""
    bpy = bpy_session
    bpy.ops.wm.read_homefile(use_empty=True)
    disk_cache_off(bpy, installed.__name__)
    yield bpy.context.scene


@pytest.fixture
def factory_scene(installed, bpy_session):
    """Blender's factory startup scene (cube, camera, light), as a new artist meets it, with the
    extension still enabled."""
    bpy = bpy_session
    bpy.ops.wm.read_homefile(use_factory_startup=True)
    disk_cache_off(bpy, installed.__name__)
    assert hasattr(bpy.ops.planet, "add") and hasattr(bpy.types.Object, "planet")
    yield bpy.context.scene


@pytest.fixture(scope="module")
def wgpu_backend():
    """The wgpu backend (Vulkan on lavapipe here, which tools/setup.sh installs). Skipped where no
    WebGPU adapter exists, unless VOXEL_PLANETS_REQUIRE_WGPU is set (tools/test.sh sets it): then its
    absence fails the run."""
    from voxel_planets.gpu.wgpu_backend import WgpuBackend
    from voxel_planets.gpu.wgpu_context import WgpuUnavailable

    try:
        backend = WgpuBackend()
    except WgpuUnavailable as exc:
        if os.environ.get("VOXEL_PLANETS_REQUIRE_WGPU"):
            raise
        pytest.skip(f"no wgpu backend here: {exc}")
    yield backend
    backend.close()


@pytest.fixture(scope="module")
def gl():
    """A GPU backend on a standalone context of this thread's own (the generator tests share one per
    module: making a context costs more than most tests)."""
    from voxel_planets.gpu.gl_backend import GlBackend

    backend = GlBackend()
    yield backend
    backend.close()

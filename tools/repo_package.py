"""Import the repository root as the package ``voxel_planets`` without installing it.

The repository root is the extension, so its directory name is whatever the clone is called. Tests of
the pure core and the benchmarks load it under the extension's own id through this helper.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
NAME = "voxel_planets"


DEV_SITE = ROOT / "out" / f"dev-site-cp{sys.version_info.major}{sys.version_info.minor}"  # one per Python


def add_bundled_wheels(offline: bool = False) -> Path:
    """Put this platform's bundled wheels (moderngl, glcontext, xatlas, wgpu, cffi, pycparser) on
    sys.path, unpacked from the same wheel files the zip bundles, so the dev environment runs exactly what
    users get."""
    import sysconfig
    import zipfile

    from tools.build_extension import download_wheels

    platform = {"linux": "linux-x64", "win32": "windows-x64"}.get(sys.platform)
    if platform is None:
        platform = "macos-arm64" if sysconfig.get_platform().endswith("arm64") else "macos-x64"
    python = f"cp{sys.version_info.major}{sys.version_info.minor}"
    wheels = [w for w in download_wheels(offline=offline, only=platform)[platform]
              if f"-{python}-" in w.name or "-py3-none-" in w.name]  # or one wheel for every Python 3
    marker = DEV_SITE / ".installed"
    wanted = "\n".join(sorted(w.name for w in wheels))
    if not marker.exists() or marker.read_text() != wanted:
        DEV_SITE.mkdir(parents=True, exist_ok=True)
        for wheel in wheels:
            with zipfile.ZipFile(wheel) as zf:
                zf.extractall(DEV_SITE)
        marker.write_text(wanted)
    if str(DEV_SITE) not in sys.path:
        sys.path.insert(0, str(DEV_SITE))
    return DEV_SITE


def load(with_wheels: bool = True, offline: bool = False):
    """The repository as `voxel_planets`; offline: use only wheels already in wheels/ (tests)."""
    if with_wheels:
        add_bundled_wheels(offline)
    if NAME in sys.modules:
        return sys.modules[NAME]
    spec = importlib.util.spec_from_file_location(
        NAME, ROOT / "__init__.py", submodule_search_locations=[str(ROOT)]
    )
    module = importlib.util.module_from_spec(spec)
    sys.modules[NAME] = module
    spec.loader.exec_module(module)
    return module

"""Build and validate one extension zip per platform with Blender's own extension tool.

1. Download the bundled wheels (moderngl, glcontext, xatlas; wgpu with cffi and pycparser) from PyPI
   for every platform and for cp311 (Blender 4.5-5.0) and cp313 (Blender 5.1+) into wheels/ (a cache;
   never committed).
2. Stage the extension into out/stage/voxel_planets with a manifest whose `wheels` and `platforms`
   list what was downloaded (the committed manifest stays as written).
3. `blender --command extension build --split-platforms` where a blender binary exists, otherwise the
   same tool shipped in the bpy wheel (bl_pkg/cli/blender_ext.py); then validate every zip.

numpy is never bundled: Blender ships it.
Usage: python tools/build_extension.py [--offline]   (prints the zip paths, linux-x64 first)
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
WHEELS = ROOT / "wheels"
STAGE = ROOT / "out" / "stage" / "voxel_planets"
DIST = ROOT / "dist"
PYTHONS = ("311", "313")

# wgpu (WebGPU through wgpu-native: Metal, Vulkan, D3D12) is one wheel per platform for every Python; it
# loads its library through cffi, whose cdef parsing needs pycparser (pure Python).
WGPU = ["wgpu==0.33.0", "cffi==2.1.1", "pycparser==3.12"]
# Blender platform -> (pip platform tags, pinned packages). macOS x64 has older moderngl/glcontext wheels
# only; no Mac gets GL 4.3 compute anyway (macOS caps at 4.1): Macs generate on Metal through wgpu.
PLATFORMS = {
    "linux-x64": (
        ["manylinux2014_x86_64", "manylinux_2_17_x86_64", "manylinux_2_28_x86_64", "manylinux_2_5_x86_64"],
        ["moderngl==5.13.0", "glcontext==3.1.0", "xatlas==0.0.11", *WGPU],
    ),
    "windows-x64": (["win_amd64"], ["moderngl==5.13.0", "glcontext==3.1.0", "xatlas==0.0.11", *WGPU]),
    "macos-arm64": (["macosx_11_0_arm64"], ["moderngl==5.13.0", "glcontext==3.1.0", "xatlas==0.0.11", *WGPU]),
    "macos-x64": (
        ["macosx_10_9_x86_64", "macosx_10_13_x86_64", "macosx_10_14_x86_64", "macosx_10_15_x86_64"],
        ["moderngl==5.12.0", "glcontext==3.0.0", "xatlas==0.0.11", *WGPU],
    ),
}
STAGE_IGNORE = shutil.ignore_patterns(
    ".git", ".venv*", "out", "wheels", "dist", "__pycache__", ".pytest_cache", ".ruff_cache", ".hypothesis",
    "*.blend1",
)


def _wheel_matches(path: Path, requirement: str, python: str, tags: list[str]) -> bool:
    name, version = requirement.split("==")
    parts = path.name[:-4].split("-")
    return (
        parts[0].lower() == name.lower()
        and parts[1] == version
        and (parts[2] == f"cp{python}" or parts[3] == "none")  # or one wheel for every Python 3
        and (parts[-1] == "any" or any(t in parts[-1].split(".") for t in tags))
    )


def download_wheels(offline: bool, only: str | None = None) -> dict[str, list[Path]]:
    """Wheel files per platform (or just `only`), downloading what the cache lacks."""
    WHEELS.mkdir(exist_ok=True)
    found: dict[str, list[Path]] = {}
    for platform, (tags, requirements) in PLATFORMS.items():
        if only and platform != only:
            continue
        for python in PYTHONS:
            for req in requirements:
                have = [w for w in WHEELS.glob("*.whl") if _wheel_matches(w, req, python, tags)]
                if not have and not offline:
                    cmd = [sys.executable, "-m", "pip", "download", "-q", "--no-deps", "--only-binary=:all:",
                           "--python-version", python, "--implementation", "cp", "-d", str(WHEELS)]
                    for tag in tags:
                        cmd += ["--platform", tag]
                    subprocess.run(cmd + [req], check=True)
                    have = [w for w in WHEELS.glob("*.whl") if _wheel_matches(w, req, python, tags)]
                if not have:
                    hint = " (run tools/build_extension.py once online)" if offline else ""
                    raise SystemExit(f"no wheel for {req} cp{python} {platform} in {WHEELS}{hint}")
                found.setdefault(platform, []).append(sorted(have)[-1])
    return found


def stage(wheels: dict[str, list[Path]]) -> Path:
    if STAGE.exists():
        shutil.rmtree(STAGE)
    shutil.copytree(ROOT, STAGE, ignore=STAGE_IGNORE)
    (STAGE / "wheels").mkdir()
    names = sorted({w.name for ws in wheels.values() for w in ws})
    for name in names:
        shutil.copy2(WHEELS / name, STAGE / "wheels" / name)
    manifest = (STAGE / "blender_manifest.toml").read_text()
    wheel_lines = "".join(f'  "./wheels/{n}",\n' for n in names)
    platforms = ", ".join(f'"{p}"' for p in PLATFORMS)
    manifest = re.sub(r"(?ms)^platforms = \[.*?\]\n", f"platforms = [{platforms}]\n", manifest)
    manifest = re.sub(r"(?ms)^wheels = \[.*?\]\n", f"wheels = [\n{wheel_lines}]\n", manifest)
    (STAGE / "blender_manifest.toml").write_text(manifest)
    return STAGE


def extension_tool() -> list[str]:
    blender = shutil.which("blender")
    if blender:
        return [blender, "--factory-startup", "--command", "extension"]
    import importlib.util

    spec = importlib.util.find_spec("bpy")
    if spec is None or not spec.submodule_search_locations:
        raise SystemExit("neither a blender binary nor the bpy wheel is available")
    base = Path(list(spec.submodule_search_locations)[0])
    tools = sorted(base.glob("*/scripts/addons_core/bl_pkg/cli/blender_ext.py"))
    if not tools:
        raise SystemExit(f"blender_ext.py not found under {base}")
    return [sys.executable, str(tools[-1])]


def _run(cmd: list[str]) -> None:
    """Run the extension tool quietly, but show everything it said when it fails."""
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(cmd[-3:])} failed:\n{done.stdout}{done.stderr}")


def build(offline: bool = False) -> list[Path]:
    wheels = download_wheels(offline)
    source = stage(wheels)
    if DIST.exists():
        shutil.rmtree(DIST)
    DIST.mkdir()
    tool = extension_tool()
    _run(tool + ["build", "--split-platforms", "--source-dir", str(source), "--output-dir", str(DIST)])
    zips = sorted(DIST.glob("*.zip"), key=lambda p: ("linux-x64" not in p.name, p.name))
    if len(zips) != len(PLATFORMS):
        raise SystemExit(f"expected {len(PLATFORMS)} zips, got {[z.name for z in zips]}")
    for z in zips:
        _run(tool + ["validate", str(z)])
    return zips


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--offline", action="store_true", help="use only wheels already in wheels/")
    args = parser.parse_args()
    for z in build(args.offline):
        print(z)


if __name__ == "__main__":
    main()

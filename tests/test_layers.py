"""The layer graph: which folder of the extension may import which, and that only the Blender glue
imports Blender. docs/architecture.md draws the same graph."""

import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BLENDER_MODULES = {"bpy", "bmesh", "mathutils", "addon_utils", "bl_math", "gpu_extras"}
# Each pure layer and the layers it may import; anything else is glue and may import every layer.
PURE_LAYERS = {
    "core": set(),
    "lod": {"core"},
    "gpu": {"core"},
    "bake": {"core", "lod", "gpu"},
    "schedule": {"core", "lod", "gpu"},
}
GLUE_LAYERS = {"properties", "operators", "panels", "scene", "material"}


def _imports(path: Path, root: Path):
    """(line, layer imported, or None) and (line, external top-level module) of one file."""
    package = path.relative_to(root).parent.parts
    ours, external = [], []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            external += [(node.lineno, a.name.split(".")[0]) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level == 0:
                external.append((node.lineno, (node.module or "").split(".")[0]))
                continue
            base = package[: len(package) - (node.level - 1)] if node.level > 1 else package
            if node.level - 1 > len(package):
                raise AssertionError(f"{path}: relative import above the extension")
            target = (*base, *(node.module.split(".") if node.module else ()))
            if target:
                ours.append((node.lineno, target[0]))
            else:  # "from .. import x": x is a layer
                ours += [(node.lineno, a.name) for a in node.names]
    return ours, external


def layer_violations(root: Path) -> list[str]:
    """Every import in the extension at `root` that breaks the layer graph."""
    found = []
    layers = {p.name for p in root.iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    unknown = layers - set(PURE_LAYERS) - GLUE_LAYERS
    found += [f"{name}/: a folder with no place in the layer graph" for name in sorted(unknown)]
    for layer in sorted(layers & set(PURE_LAYERS)):
        for path in sorted((root / layer).rglob("*.py")):
            ours, external = _imports(path, root)
            where = path.relative_to(root)
            found += [f"{where}:{line}: {layer} imports {target}" for line, target in ours
                      if target != layer and target not in PURE_LAYERS[layer]]
            found += [f"{where}:{line}: {layer} imports {name}" for line, name in external if name in BLENDER_MODULES]
    return found


def test_layers_import_only_what_the_graph_allows():
    assert layer_violations(ROOT) == []


def test_the_layer_check_catches_each_kind_of_break(tmp_path):
    def write(rel, text=""):
        path = tmp_path / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)

    for layer in (*PURE_LAYERS, *GLUE_LAYERS):
        write(f"{layer}/__init__.py")
    write("gpu/backend.py", "from ..lod import plan\n")  # gpu must not see lod
    write("core/settings.py", "import bpy\n")  # the core never imports Blender
    write("schedule/deep/stream.py", "from ...scene import live\n")  # the pure scheduling never imports glue
    write("lod/ok.py", "from ..core import chunks\nfrom . import cubes\nimport numpy\n")
    write("scene/glue.py", "import bpy\nfrom ..schedule import stream\n")
    write("extras/__init__.py")
    assert sorted(layer_violations(tmp_path)) == [
        "core/settings.py:1: core imports bpy",
        "extras/: a folder with no place in the layer graph",
        "gpu/backend.py:1: gpu imports lod",
        "schedule/deep/stream.py:1: schedule imports scene",
    ]


def test_every_layer_states_its_rule():
    for layer in (*PURE_LAYERS, *GLUE_LAYERS):
        readme = ROOT / layer / "README.md"
        assert readme.exists(), f"{layer}/ has no README"
        assert "**Rule:**" in readme.read_text(), f"{layer}/README.md states no import rule"


def test_pure_layers_import_with_blender_absent():
    code = (
        "import sys; sys.modules.update(bpy=None, bmesh=None, mathutils=None);"
        f"sys.path.insert(0, {str(ROOT)!r}); from tools import repo_package; repo_package.load();"
        "import voxel_planets.core.settings, voxel_planets.lod, voxel_planets.gpu, voxel_planets.gpu.reference,"
        " voxel_planets.bake, voxel_planets.schedule.stream, voxel_planets.schedule.lookahead,"
        " voxel_planets.schedule.heap"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)

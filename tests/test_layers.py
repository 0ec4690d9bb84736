"""The layer graph: which folder of the extension may import which, and that only the Blender glue
imports Blender. docs/architecture.md draws the same graph."""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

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
# Each glue layer and the glue layers below it that it may import; every glue layer may import every
# pure layer, and only __init__.py (registration) sees them all.
GLUE_LAYERS = {
    "material": set(),
    "properties": {"material"},
    "scene": {"material", "properties"},
    "operators": {"material", "properties", "scene"},
    "panels": {"material", "properties", "scene", "operators"},
}


def _relative_imports(path: Path, root: Path):
    """(line, module path parts, names) of each relative import of one file, at any depth (an import
    inside a function ties the files as much as one at the top)."""
    package = path.relative_to(root).parent.parts
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.ImportFrom) and node.level > 0:
            if node.level - 1 > len(package):
                raise AssertionError(f"{path}: relative import above the extension")
            base = package[: len(package) - (node.level - 1)] if node.level > 1 else package
            yield node.lineno, (*base, *(node.module.split(".") if node.module else ())), [a.name for a in node.names]


def _imports(path: Path, root: Path):
    """(line, layer imported, or None) and (line, external top-level module) of one file."""
    ours, external = [], []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            external += [(node.lineno, a.name.split(".")[0]) for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            external.append((node.lineno, (node.module or "").split(".")[0]))
    for line, target, names in _relative_imports(path, root):
        if target:
            ours.append((line, target[0]))
        else:  # "from .. import x": x is a layer
            ours += [(line, name) for name in names]
    return ours, external


def _module_file(root: Path, parts: tuple, name: str | None = None) -> Path | None:
    """The file an import names: parts as a module, or `name` inside parts as a package."""
    where = root.joinpath(*parts)
    if name is not None and (where / f"{name}.py").exists():
        return where / f"{name}.py"
    if where.with_suffix(".py").exists() and parts:
        return where.with_suffix(".py")
    if (where / "__init__.py").exists():
        return where / "__init__.py"
    return None


def import_circles(root: Path) -> list[list[str]]:
    """Every set of files that import each other in a loop (strongly connected, two files or more),
    each sorted, from the extension's own relative imports."""
    files = sorted(p for layer in (*PURE_LAYERS, *GLUE_LAYERS) if (root / layer).is_dir()
                   for p in (root / layer).rglob("*.py"))
    graph: dict[Path, set[Path]] = {}
    for path in files:
        targets = graph.setdefault(path, set())
        for _, parts, names in _relative_imports(path, root):
            for name in names:
                target = _module_file(root, parts, name)
                if target is not None and target != path:
                    targets.add(target)
    index: dict[Path, int] = {}
    low: dict[Path, int] = {}
    stack: list[Path] = []
    circles = []

    def visit(node: Path) -> None:  # Tarjan's strongly connected components
        index[node] = low[node] = len(index)
        stack.append(node)
        for nxt in graph.get(node, ()):
            if nxt not in index:
                visit(nxt)
                low[node] = min(low[node], low[nxt])
            elif nxt in stack:
                low[node] = min(low[node], index[nxt])
        if low[node] == index[node]:
            component = []
            while True:
                top = stack.pop()
                component.append(str(top.relative_to(root)))
                if top == node:
                    break
            if len(component) > 1:
                circles.append(sorted(component))

    for path in files:
        if path not in index:
            visit(path)
    return sorted(circles)


def layer_violations(root: Path) -> list[str]:
    """Every import in the extension at `root` that breaks the layer graph."""
    found = []
    layers = {p.name for p in root.iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    unknown = layers - set(PURE_LAYERS) - set(GLUE_LAYERS)
    found += [f"{name}/: a folder with no place in the layer graph" for name in sorted(unknown)]
    for layer in sorted(layers & set(PURE_LAYERS)):
        for path in sorted((root / layer).rglob("*.py")):
            ours, external = _imports(path, root)
            where = path.relative_to(root)
            found += [f"{where}:{line}: {layer} imports {target}" for line, target in ours
                      if target != layer and target not in PURE_LAYERS[layer]]
            found += [f"{where}:{line}: {layer} imports {name}" for line, name in external if name in BLENDER_MODULES]
    for layer in sorted(layers & set(GLUE_LAYERS)):
        for path in sorted((root / layer).rglob("*.py")):
            ours, _ = _imports(path, root)
            where = path.relative_to(root)
            found += [f"{where}:{line}: {layer} imports {target}, a glue layer above it" for line, target in ours
                      if target in GLUE_LAYERS and target != layer and target not in GLUE_LAYERS[layer]]
    return found


def test_layers_import_only_what_the_graph_allows():
    assert layer_violations(ROOT) == []


def test_no_files_import_each_other_in_a_circle():
    assert import_circles(ROOT) == []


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
    write("material/surface.py", "from ..scene.region_objects import UID_PROP\n")  # material sits below scene
    write("operators/add.py", "from ..scene import glue\nfrom ..material import surface\n")
    assert sorted(layer_violations(tmp_path)) == [
        "core/settings.py:1: core imports bpy",
        "extras/: a folder with no place in the layer graph",
        "gpu/backend.py:1: gpu imports lod",
        "material/surface.py:1: material imports scene, a glue layer above it",
        "schedule/deep/stream.py:1: schedule imports scene",
    ]


def test_the_circle_check_catches_a_circle(tmp_path):
    def write(rel, text=""):
        path = tmp_path / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)

    write("core/__init__.py")
    write("core/settings.py", "from .edits import Edits\n")
    write("core/edits.py", "def f():\n    from .chunks import key_array\n")  # a lazy import ties them too
    write("core/chunks.py", "from .settings import CHUNK_CELLS\n")
    write("core/regions.py", "from .chunks import key_array\nfrom . import settings\n")  # downward only
    write("material/__init__.py")
    write("material/shells.py", "from . import ocean\n")
    write("material/ocean.py", "from .shells import ensure_shell\n")
    assert import_circles(tmp_path) == [["core/chunks.py", "core/edits.py", "core/settings.py"],
                                        ["material/ocean.py", "material/shells.py"]]


def test_every_layer_states_its_rule():
    for layer in (*PURE_LAYERS, *GLUE_LAYERS):
        readme = ROOT / layer / "README.md"
        assert readme.exists(), f"{layer}/ has no README"
        assert "**Rule:**" in readme.read_text(), f"{layer}/README.md states no import rule"


@pytest.mark.subprocess
def test_pure_layers_import_with_blender_absent():
    code = (
        "import sys; sys.modules.update(bpy=None, bmesh=None, mathutils=None);"
        f"sys.path.insert(0, {str(ROOT)!r}); from tools import repo_package; repo_package.load();"
        "import voxel_planets.core.settings, voxel_planets.lod, voxel_planets.gpu, voxel_planets.gpu.reference,"
        " voxel_planets.bake, voxel_planets.schedule.stream, voxel_planets.schedule.lookahead,"
        " voxel_planets.schedule.heap"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)

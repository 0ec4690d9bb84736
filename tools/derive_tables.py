"""Write gpu/derived_tables.py: the marching-cubes and transition-cell triangle tables that
gpu/mc_tables.py and gpu/transvoxel_tables.py derive from first principles. Deriving them takes about
half a second, which every first generation of a Blender session would pay; the extension ships the
result instead, and tests/test_shader_constants.py checks it against a fresh derivation.

Usage: .venv/bin/python tools/derive_tables.py   (after changing either derivation)
"""

from __future__ import annotations

import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from tools import repo_package  # noqa: E402

OUT = ROOT / "gpu" / "derived_tables.py"
HEADER = '''"""The triangle tables gpu/mc_tables.py and gpu/transvoxel_tables.py derive, as tools/derive_tables.py
wrote them, packed as gpu/packed_tables.py says. Do not edit; re-run the tool after changing a
derivation (a test fails until then)."""
'''


def encoded(array) -> str:
    """The packed array, split into lines that fit the project's width."""
    from voxel_planets.gpu.packed_tables import encode

    lines = textwrap.wrap(encode(array), 100)
    return "(\n" + "".join(f'    "{line}"\n' for line in lines) + ")"


def source() -> str:
    """The text of gpu/derived_tables.py for the derivations as they are now."""
    repo_package.load()
    from voxel_planets.gpu import mc_tables, transvoxel_tables

    parts = [HEADER]
    for name, (table, counts) in (("MC", mc_tables.derive()), ("TRANSITION", transvoxel_tables.derive())):
        parts.append(f"\n{name}_TABLE = {encoded(table)}\n{name}_COUNTS = {encoded(counts)}\n")
    return "".join(parts)


if __name__ == "__main__":
    OUT.write_text(source())
    print(f"wrote {OUT.relative_to(ROOT)}")

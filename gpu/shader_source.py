"""Load compute shaders from gpu/shaders/, resolving #include "file" with #line directives.

Every constant of gpu/shader_constants.py, then `defines`, are inserted right after #version, so the
numbers a shader shares with Python (grid sizes, bindings, work-group sizes) have one definition.
Includes named in GENERATED are written by Python (the Params block from its field table). Each file
gets a GLSL source-string number, so a compiler message "0:12(3)" or "2:40" can be mapped back to the
file and line by `describe_error`.
"""

from __future__ import annotations

import re
from pathlib import Path

from .noise_params import params_block_glsl
from .shader_constants import shader_constants

SHADER_DIR = Path(__file__).resolve().parent / "shaders"
GENERATED = {"params_block.glsl": params_block_glsl}
_INCLUDE = re.compile(r'^\s*#include\s+"([^"]+)"\s*$')


class ShaderSource:
    def __init__(self, name: str, defines: dict[str, object] | None = None):
        self.name = name
        self.files: list[str] = []
        merged = {**shader_constants(), **(defines or {})}
        self._defines = [f"#define {k} {v}" for k, v in merged.items()]
        self.text = "\n".join(self._expand(name, set())) + "\n"

    def _expand(self, name: str, seen: set[str]) -> list[str]:
        if name in seen:
            raise ValueError(f"shader include cycle through {name}")
        seen = seen | {name}
        number = len(self.files)
        self.files.append(name)
        out = []
        text = GENERATED[name]() if name in GENERATED else (SHADER_DIR / name).read_text()
        for lineno, line in enumerate(text.splitlines(), start=1):
            match = _INCLUDE.match(line)
            if match:
                out.extend(self._expand(match.group(1), seen))
                out.append(f"#line {lineno + 1} {number}")
            else:
                out.append(line)
                if lineno == 1 and line.startswith("#version"):
                    out.extend(self._defines)
                    out.append(f"#line 2 {number}")
        return out

    def describe_error(self, message: str) -> str:
        """Replace 'N:LINE' source references in a compiler message by 'file:LINE'."""

        def name_of(match: re.Match) -> str:
            n = int(match.group(1))
            return f"{self.files[n]}:{match.group(2)}" if n < len(self.files) else match.group(0)

        return re.sub(r"\b(\d+):(\d+)", name_of, message)

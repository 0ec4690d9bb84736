"""Our GLSL compute shaders made acceptable to naga, wgpu's GLSL front end, and the bindings they declare.

The shaders are written once, for GL 4.3 (gpu/shaders/); naga reads GLSL 450 with a few differences,
which this bridges without a second copy of any pass:
- no `precise` qualifier (defined empty): a WebGPU compiler may fuse or reorder float arithmetic, so
  where that was seen to change a result the shaders hold() the values instead (params.glsl);
- no `lf` double literals (written as double(...));
- no loose uniforms: each pass's `uniform uint name;` become members of one PassUniforms block;
- no write-only storage buffers (they become read-write);
- one binding namespace per group: storage buffers stay in group 0 at their GL binding, uniform blocks
  move to group 1 and the pass uniforms to group 2;
- no imulExtended: noise.glsl multiplies in 16-bit parts where WGPU is defined (wide_multiply.glsl);
- no doubles on some GPUs (Metal): NO_F64 makes the shaders use float-float (float_float.glsl).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

STORAGE_GROUP, UNIFORM_GROUP, PASS_GROUP = 0, 1, 2
_LOOSE_UNIFORM = re.compile(r"^\s*uniform\s+(uint|int|float)\s+(\w+)\s*;.*$")
_DECLARATION = re.compile(
    r"layout\s*\(([^)]*)\)\s*((?:readonly|writeonly|coherent|restrict|\s)*)\s*(buffer|uniform)\s+(\w+)")
_DOUBLE_LITERAL = re.compile(r"\b(\d+(?:\.\d*)?(?:e[+-]?\d+)?)lf\b", re.IGNORECASE)


@dataclass(frozen=True)
class Binding:
    group: int
    binding: int
    kind: str  # "uniform", "storage" or "read-only-storage" (wgpu's buffer binding types)
    block: str  # the block's name in the shader


@dataclass(frozen=True)
class NagaShader:
    text: str
    bindings: tuple[Binding, ...]
    uniforms: tuple[str, ...]  # the PassUniforms members, in order: one 4-byte slot each


def naga_glsl(text: str, defines: dict[str, str], f64: bool = True) -> NagaShader:
    """The expanded source of a ShaderSource (with its #defines, `defines`) rewritten for naga; without
    f64 (the device has no doubles) NO_F64 is defined, and the shaders compute in float-float instead."""
    lines = text.splitlines()
    if not lines or not lines[0].startswith("#version"):
        raise ValueError("a compute shader starts with #version")
    uniforms: list[str] = []
    out = ["#version 450", "#define WGPU 1", "#define precise", *([] if f64 else ["#define NO_F64 1"])]
    for line in lines[1:]:
        loose = _LOOSE_UNIFORM.match(line)
        if loose:
            if loose.group(1) != "uint":
                raise ValueError(f"pass uniform {loose.group(2)} must be a uint")
            if loose.group(2) not in uniforms:
                uniforms.append(loose.group(2))
            out.append("")  # keeps the line numbers of #line directives true
            continue
        out.append(_DOUBLE_LITERAL.sub(r"double(\1)", line))
    source = "\n".join(out)
    bindings = []

    def grouped(match: re.Match) -> str:
        qualifiers, access, storage, block = match.groups()
        binding = _binding_number(qualifiers, defines)
        if storage == "uniform":
            group, kind = UNIFORM_GROUP, "uniform"
        else:
            group, kind = STORAGE_GROUP, ("read-only-storage" if "readonly" in access else "storage")
        bindings.append(Binding(group, binding, kind, block))
        access = access.replace("writeonly", "")  # WebGPU storage is read-only or read-write
        return f"layout({qualifiers}, set = {group}) {access}{storage} {block}"

    source = _DECLARATION.sub(grouped, source)
    if uniforms:
        members = " ".join(f"uint {name};" for name in uniforms)
        block = f"layout(std140, set = {PASS_GROUP}, binding = 0) uniform PassUniforms {{ {members} }};"
        source = source.replace("\n", "\n" + block + "\n", 1)  # after #version, before any use
        bindings.append(Binding(PASS_GROUP, 0, "uniform", "PassUniforms"))
    seen: dict[tuple[int, int], Binding] = {}
    for b in bindings:
        other = seen.setdefault((b.group, b.binding), b)
        if other.block != b.block:
            raise ValueError(f"{b.block} and {other.block} share binding {b.group}:{b.binding}")
    return NagaShader(source + "\n", tuple(seen.values()), tuple(uniforms))


def _binding_number(qualifiers: str, defines: dict[str, str]) -> int:
    match = re.search(r"\bbinding\s*=\s*(\w+)", qualifiers)
    if not match:
        raise ValueError(f"a block without a binding: layout({qualifiers})")
    value = match.group(1)
    return int(defines.get(value, value))

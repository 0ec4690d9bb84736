"""No number in a shader that Python also defines: grid and array sizes, layer bits, noise channels,
work-group sizes and buffer bindings reach the shaders from gpu/shader_constants.py, and the Params
block from its field table."""

import re

import numpy as np
from helpers import NOISY
from voxel_planets.gpu import noise_params as np_params
from voxel_planets.gpu.block_packing import pack_params
from voxel_planets.gpu.shader_constants import STORAGE_BINDINGS, UNIFORM_BINDINGS, shader_constants
from voxel_planets.gpu.shader_source import SHADER_DIR, ShaderSource

# An integer literal where a shared number belongs: a binding, a work-group size, an array length,
# a layer bit tested in #if, and a constant the shader would declare itself.
_LITERAL_RULES = (
    ("binding", re.compile(r"\bbinding\s*=\s*\d")),
    ("work-group size", re.compile(r"\blocal_size_[xyz]\s*=\s*(?!1\b)\d")),
    ("array length", re.compile(r"\b(?:uint|int|float|double|bool|[iud]?vec[234])(?:\s+\w+)?\s*\[\s*\d")),
    ("layer bit", re.compile(r"LAYER_FLAGS\s*&\s*\d")),
)


def shader_literal_problems(text: str, file: str = "shader") -> list[str]:
    """The places in one shader file that spell out a number Python defines."""
    problems = []
    names = "|".join(sorted(shader_constants(), key=len, reverse=True))
    redefined = re.compile(rf"^\s*(?:const\s+\w+\s+|#define\s+)({names})\b")
    for lineno, line in enumerate(text.splitlines(), start=1):
        code = line.split("//", 1)[0]
        for what, rule in _LITERAL_RULES:
            if rule.search(code):
                problems.append(f"{file}:{lineno}: {what} written as a number: {line.strip()}")
        match = redefined.match(code)
        if match:
            problems.append(f"{file}:{lineno}: {match.group(1)} is defined in Python, not here")
    return problems


def test_no_shader_hard_codes_a_number_python_defines():
    problems = []
    for path in sorted(SHADER_DIR.glob("*.*")):
        problems += shader_literal_problems(path.read_text(), path.name)
    assert problems == []


def test_the_check_catches_each_kind_of_hard_coded_number():
    broken = "\n".join([
        "layout(std430, binding = 12) buffer Signs { uint signs[]; };",
        "layout(local_size_x = 64) in;",
        "shared uint prefix_values[64];",
        "int transition_table[512 * 36];",
        "#if (LAYER_FLAGS & 16)",
        "const uint CELLS = 16u;",
        "#define GRID 19u",
        "layout(local_size_x = 1) in;  // a single invocation is not a shared size",
        "float v = values[0]; // indexing is fine: values[3]",
    ])
    problems = shader_literal_problems(broken)
    assert [p.split(": ")[1] for p in problems] == [
        "binding written as a number", "work-group size written as a number", "array length written as a number",
        "array length written as a number", "layer bit written as a number", "CELLS is defined in Python, not here",
        "GRID is defined in Python, not here"]


def test_every_binding_is_used_once_and_declared_by_name():
    numbers = [*STORAGE_BINDINGS.values()]
    assert len(set(numbers)) == len(numbers) and len(set(UNIFORM_BINDINGS.values())) == len(UNIFORM_BINDINGS)
    text = "\n".join(p.read_text() for p in SHADER_DIR.glob("*.*"))
    declared = set(re.findall(r"\bbinding\s*=\s*BINDING_(\w+)", text))
    assert declared == {n.upper() for n in (*STORAGE_BINDINGS, *UNIFORM_BINDINGS)}


def test_the_params_block_and_its_packing_come_from_one_table():
    source = ShaderSource("density.comp").text
    block = source[source.index("uniform Params {"):source.index("};", source.index("uniform Params {"))]
    constants = shader_constants()
    table = [(kind, name, None if length is None else int(length)) for kind, name, length in np_params.PARAMS_BLOCK]
    # With doubles (GL, most wgpu devices) and without (NO_F64: a uvec2 of the same std140 size each).
    for keep, expected in ((2, table), (1, [("uvec2", f"{n}_bits", None) if k == "double" else (k, n, ln)
                                            for k, n, ln in table])):
        variant = re.sub(r"#ifdef NO_F64\n(.*?)#else\n(.*?)#endif\n", rf"\{keep}", block, flags=re.S)
        members = re.findall(r"^\s+(\w+) (\w+)(?:\[(\w+)\])?;", variant, re.M)
        assert [(k, n, None if not ln else int(str(constants.get(ln, ln)).rstrip("u")))
                for k, n, ln in members] == expected
    # Every field is packed where std140 puts it: the block's size is what the table's layout adds up to.
    packed = pack_params(np_params.noise_params(NOISY))
    size = 0
    for kind, _, length in table:
        item = 8 if kind == "double" else 4
        size += -size % (16 if length else item)
        size += 16 * length if length else item
    assert len(packed) == size
    # The layer constants land at their offsets, the last field last.
    last = np.frombuffer(packed[-4:], "<f4")[0]
    assert last == np_params.noise_params(NOISY).layer[table[-1][1]]

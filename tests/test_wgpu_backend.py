"""The wgpu backend (WebGPU: Metal, Vulkan, D3D12; Vulkan on lavapipe here) against the GL backend and
the numpy reference: every pass and terrain layer, transition cells, edits in both record layouts, a
whole plan closed, the output buffers grown and the density cache; then how the worker picks a backend.

WebGPU lets a shader compiler fuse a multiply and an add (WGSL and naga have no `precise`), so on any
driver the two GPU backends agree within the tolerance the GL backend holds against the reference; on
lavapipe (the adapter here and in CI) the shaders' hold()s make them agree bit for bit, which these
tests then require. One backend's output is bit-identical from run to run and across shared faces.
Each of these runs twice: with doubles, and with the float-float distances of GPUs that have none
(Metal), which lavapipe runs when asked to leave its doubles off.
"""

from dataclasses import replace

import numpy as np
import pytest
from helpers import (
    CAVES,
    NOISY,
    assert_closed_plan,
    generate,
    surface_keys,
    viewer_at,
)
from voxel_planets.core.chunks import chunk_origin, chunk_step
from voxel_planets.core.edits import Edits, make_edit
from voxel_planets.core.settings import LodSettings, NoiseSettings, PlanetSettings, TerrainLayers
from voxel_planets.gpu import ChunkWorker, api
from voxel_planets.gpu.compute_passes import GPU_SLICE_ROWS
from voxel_planets.gpu.gl_context import runs_on_cpu
from voxel_planets.gpu.layout import CELLS
from voxel_planets.gpu.naga_source import naga_glsl
from voxel_planets.gpu.reference import ReferenceBackend, density_grid
from voxel_planets.gpu.shader_source import SHADER_DIR
from voxel_planets.gpu.wgpu_backend import WgpuBackend
from voxel_planets.lod import plan, transition_masks

# Every layer the density pass has code for, on: warp, ridges, erosion, continents, craters, terraces, caves.
EVERY_LAYER = PlanetSettings(
    radius=300.0, voxel_size=4.0,
    noise=NoiseSettings(seed=5, frequency=1 / 80, amplitude=35.0, octaves=5, min_height=0.1),
    layers=TerrainLayers(continent_frequency=1 / 400, warp=True, warp_frequency=1 / 150, warp_amplitude=15.0,
                         terraces=True, terrace_step=6.0, caves=True, cave_frequency=1 / 40, cave_depth_min=6.0,
                         craters=True, crater_frequency=1 / 120))
PLANETS = {"plain": NOISY, "default-layers": replace(NOISY, layers=TerrainLayers()), "caves": CAVES,
           "every-layer": EVERY_LAYER}


@pytest.fixture(scope="module", params=["f64", "float-float"])
def webgpu(request, wgpu_backend):
    """The wgpu backend with doubles and, as on Metal, without."""
    if request.param == "f64":
        yield wgpu_backend
        return
    backend = WgpuBackend(f64=False)
    assert not backend.ctx.f64
    yield backend
    backend.close()


def bit_exact_here(backend) -> bool:
    """Whether this adapter is lavapipe, where the wgpu shaders give OpenGL's bits (other drivers may
    fuse where no hold() stops them)."""
    return "llvmpipe" in backend.name


def assert_same_meshes(a, b):
    """One backend's output, bit for bit."""
    assert len(a) == len(b)
    for x, y in zip(a, b):
        assert (x.key, x.transitions, x.coarse_vertices) == (y.key, y.transitions, y.coarse_vertices)
        np.testing.assert_array_equal(x.positions, y.positions)
        np.testing.assert_array_equal(x.normals, y.normals)
        np.testing.assert_array_equal(x.triangles, y.triangles)


def assert_meshes_agree(a, b, planet):
    """Two backends' output: the same triangles, vertices within 1e-4 of a cell, normals within 1e-3
    (what tests/test_gpu_generator.py holds the GL backend to against the reference)."""
    assert len(a) == len(b)
    for x, y in zip(a, b):
        assert (x.key, x.transitions, x.coarse_vertices) == (y.key, y.transitions, y.coarse_vertices)
        np.testing.assert_array_equal(x.triangles, y.triangles)
        step = planet.voxel_size * chunk_step(x.key)
        if x.vertex_count:
            assert np.abs(x.positions - y.positions).max() <= 1e-4 * step
            assert np.abs(x.normals - y.normals).max() <= 1e-3


def test_the_adapter_is_named_for_the_panel(wgpu_backend):
    assert wgpu_backend.name.split(", ")[0] in ("Vulkan", "Metal", "D3D12")
    assert len(wgpu_backend.name.split(", ", 1)[1]) > 0


@pytest.mark.parametrize("name", PLANETS)
def test_density_is_the_gl_density_to_float_rounding(webgpu, gl, name):
    planet = PLANETS[name]
    keys = surface_keys(planet, 0, 24) + surface_keys(planet, 1, 8) + surface_keys(planet, 2, 4)
    grids = webgpu.density_grids(keys, planet)
    theirs = gl.density_grids(keys, planet)
    assert (grids < 0).any() and (grids > 0).any()
    assert np.abs(grids - theirs).max() <= 1e-4 * planet.noise.amplitude
    assert np.mean(grids != theirs) < 0.01  # a fused multiply-add here and there, not another formula
    if bit_exact_here(webgpu):
        np.testing.assert_array_equal(grids, theirs)
    for key, grid in zip(keys[::5], grids[::5]):
        assert np.abs(grid - density_grid(key, planet)).max() <= 1e-4 * planet.noise.amplitude


@pytest.mark.parametrize("well_shaped", [True, False], ids=["well-shaped", "plain"])
@pytest.mark.parametrize("name", ["plain", "every-layer"])
def test_meshes_with_transition_cells_are_the_gl_meshes(webgpu, gl, name, well_shaped):
    planet = replace(PLANETS[name], well_shaped_triangles=well_shaped)
    keys = sorted(plan(viewer_at((-0.5, 0.6, 0.4), 20.0, planet), planet, LodSettings(rings=1)))
    masks = transition_masks(keys)
    chosen = [k for k in keys if masks[k]][:24] + [k for k in keys if not masks[k]][:8]
    transitions = [masks[k] for k in chosen]
    ours = webgpu.generate(chosen, planet, transitions=transitions)
    assert sum(m.coarse_vertices for m in ours) > 0 and sum(m.triangle_count for m in ours) > 1000
    theirs = gl.generate(chosen, planet, transitions=transitions)
    assert_meshes_agree(ours, theirs, planet)
    if bit_exact_here(webgpu):
        assert_same_meshes(ours, theirs)
    assert_meshes_agree(ours, ReferenceBackend().generate(chosen, planet, transitions=transitions), planet)


def test_edits_in_a_uniform_block_and_in_storage_match_gl_and_the_reference(webgpu, gl):
    up = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    rows = [make_edit("ADD", up * 300.0, 14.0, 1.0, 4.0, "SPHERE", None),
            make_edit("SUBTRACT", up * 304.0 + 6.0, 9.0, 0.8, 2.0, "BOX", None),
            make_edit("FLATTEN", up * 298.0 - 4.0, 16.0, 0.6, 2.0, "SPHERE", None),
            make_edit("SUBTRACT", up * 300.0, 5.0, 1.0, 0.0, "CAPSULE", up * 300.0 + np.cross(up, [0, 0, 1]) * 20),
            make_edit("ADD", up * 296.0 - 8.0, 10.0, 1.0, 2.0, roughness=0.8)]  # rough: the value noise
    planet = replace(NOISY, edits=Edits(np.array(rows)))
    near = [k for k in surface_keys(planet, 0) if np.linalg.norm(np.add(chunk_origin(k), 8) * 4.0 - up * 300.0) < 70]
    keys = near[:16]
    assert len(keys) >= 4
    masks = [(i * 37) % 64 for i in range(len(keys))]
    ours = webgpu.generate(keys, planet, transitions=masks)
    theirs = gl.generate(keys, planet, transitions=masks)
    assert_meshes_agree(ours, theirs, planet)
    if bit_exact_here(webgpu):
        assert_same_meshes(ours, theirs)
    assert_meshes_agree(ours, ReferenceBackend().generate(keys, planet, transitions=masks), planet)
    unedited = webgpu.density_grids(keys, NOISY)
    grids = webgpu.density_grids(keys, planet)
    assert (np.signbit(grids) != np.signbit(unedited)).any()  # the edits are there
    uniform_block = webgpu._max_uniform_edits
    webgpu._max_uniform_edits = 2  # more records than that: the storage-buffer variant
    try:
        webgpu._density_variants.clear()
        np.testing.assert_array_equal(webgpu.density_grids(keys, planet), grids)
    finally:
        webgpu._max_uniform_edits = uniform_block
        webgpu._density_variants.clear()


@pytest.mark.parametrize("planet", [NOISY, CAVES], ids=["rough", "caves"])
def test_a_whole_plan_is_closed_and_two_manifold(webgpu, planet):
    keys = plan(viewer_at((0.2, -0.7, 0.5), 30.0, planet), planet, LodSettings(rings=2))
    assert len({k[0] for k in keys}) > 1
    meshes = generate(webgpu, keys, planet)
    assert_closed_plan(meshes, planet)


def test_earth_radius_at_one_metre_voxels_has_no_float32_jitter(webgpu):
    """A bare sphere (no relief): float32 planet-space arithmetic would put vertices ~0.5 m off."""
    earth = PlanetSettings(layers=TerrainLayers(continents=False, ridges=False, erosion=False),
                           radius=6_371_000.0, voxel_size=1.0,
                           noise=NoiseSettings(frequency=1 / 2000, amplitude=0.0, min_height=0.0))
    s = 6_371_000.0 / np.sqrt(2) / CELLS
    keys = [(0, int(s), 0, int(s)), (0, int(s), 0, int(s) - 1), (0, int(s) - 1, 0, int(s))]
    meshes = webgpu.generate(keys, earth)
    p = np.concatenate([m.planet_positions() for m in meshes])
    assert len(p) > 100
    assert np.abs(np.linalg.norm(p, axis=1) - earth.radius).max() < 1e-3  # metres
    ref = ReferenceBackend().generate(keys[:1], earth)[0]
    assert np.abs(ref.positions - meshes[0].positions).max() <= 1e-4


def test_overflowing_output_is_grown_and_rerun_and_the_cache_changes_nothing(gl):
    keys = surface_keys(NOISY, 0, 32)
    small = WgpuBackend(vertices_per_chunk=8, triangles_per_chunk=8)
    try:
        first = small.generate(keys, NOISY)
        assert small.last.reruns >= 1 and small.last.cached == 0
        again = small.generate(keys, NOISY)
        assert small.last.cached == len(keys) and small.last.reruns == 0
    finally:
        small.close()
    assert_same_meshes(first, again)
    assert_meshes_agree(first, gl.generate(keys, NOISY), NOISY)


def test_a_gpu_s_slicing_of_the_density_pass_gives_the_cpu_driver_s_bits(wgpu_backend):
    """lavapipe is a CPU driver, so the density pass lists its samples in large work groups; a GPU's
    small ones (GPU_SLICE_ROWS) give every sample the same value."""
    assert runs_on_cpu(wgpu_backend.ctx.info)
    keys = surface_keys(EVERY_LAYER, 0, 16) + surface_keys(EVERY_LAYER, 1, 4)
    sliced = WgpuBackend(slice_rows=GPU_SLICE_ROWS)
    try:
        np.testing.assert_array_equal(sliced.density_grids(keys, EVERY_LAYER),
                                      wgpu_backend.density_grids(keys, EVERY_LAYER))
    finally:
        sliced.close()


def test_the_wide_multiply_gives_imul_extended_bits(wgpu_backend):
    """naga lacks imulExtended; wide_multiply.glsl builds it from 16-bit parts."""
    ctx = wgpu_backend.ctx
    source = ("#version 430\nlayout(local_size_x = 64) in;\n" + (SHADER_DIR / "wide_multiply.glsl").read_text() +
              "layout(std430, binding = 0) buffer Io { ivec4 io[]; };\n"
              "void main() { uint i = gl_GlobalInvocationID.x; int hi, lo;\n"
              "  mul_extended(io[i].x, io[i].y, hi, lo); io[i].zw = ivec2(hi, lo); }\n")
    rng = np.random.default_rng(4)
    edge = [0, 1, -1, 2**31 - 1, -(2**31), 0x55555556, -0x55555556, 65535, 65536, -65536]
    a = np.concatenate([edge * len(edge), rng.integers(-(2**31), 2**31, 1024 - len(edge) ** 2)]).astype(np.int64)
    b = np.concatenate([np.repeat(edge, len(edge)), rng.integers(-(2**31), 2**31, 1024 - len(edge) ** 2)])
    data = np.zeros((1024, 4), dtype="<i4")
    data[:, 0], data[:, 1] = a, b
    buf = ctx.buffer(data.tobytes())
    buf.bind_to_storage_buffer(0)
    program = ctx.compute_shader(source)
    program.run(1024 // 64)
    out = np.frombuffer(buf.read(), dtype="<i4").reshape(-1, 4)
    product = [int(x) * int(y) for x, y in zip(a, b)]
    np.testing.assert_array_equal(out[:, 2], [p >> 32 for p in product])
    np.testing.assert_array_equal(out[:, 3].view("<u4"), [p & 0xFFFFFFFF for p in product])
    buf.release()
    program.release()


def test_naga_source_moves_loose_uniforms_into_a_block_and_groups_the_bindings():
    text = ("#version 430\nlayout(std430, binding = BINDING_A) readonly buffer A { uint a[]; };\n"
            "layout(std430, binding = 2) writeonly buffer B { uint b[]; };\n"
            "layout(std140, binding = 2) uniform U { double d; };\n"
            "uniform uint count;\nuniform uint count;\nvoid main() { double x = 1.5lf; }\n")
    shader = naga_glsl(text, {"BINDING_A": "1"})
    assert shader.uniforms == ("count",)
    got = {(b.group, b.binding): (b.kind, b.block) for b in shader.bindings}
    assert got == {(0, 1): ("read-only-storage", "A"), (0, 2): ("storage", "B"), (1, 2): ("uniform", "U"),
                   (2, 0): ("uniform", "PassUniforms")}
    assert "double(1.5)" in shader.text and "writeonly" not in shader.text and "uniform uint count" not in shader.text
    with pytest.raises(ValueError, match="scale must be a uint"):
        naga_glsl("#version 430\nuniform float scale;\n", {})


# -- choosing a backend -------------------------------------------------------------------------

def no_gl(monkeypatch):
    from voxel_planets.gpu import gl_backend

    def unavailable():
        raise gl_backend.GlUnavailable("no OpenGL 4.3 compute (test)")

    monkeypatch.setattr(gl_backend, "create_context", unavailable)


def no_wgpu(monkeypatch):
    from voxel_planets.gpu import wgpu_context

    def unavailable(power_preference="high-performance", f64=True):
        raise wgpu_context.WgpuUnavailable("no WebGPU adapter (test)")

    monkeypatch.setattr(wgpu_context, "request_device", unavailable)


def test_without_opengl_auto_generates_on_wgpu_as_a_mac_does(wgpu_backend, gl, monkeypatch):
    no_gl(monkeypatch)
    keys = surface_keys(NOISY, 2)
    api.stop_shared_workers()  # the panel's line names the shared worker: start one without OpenGL
    try:
        worker = api.shared_worker("auto")
        assert worker.fallback_reason is None and worker.backend_name == wgpu_backend.name
        meshes = worker.generate(keys, NOISY)
        assert api.backend_status() == f"GPU: {wgpu_backend.name}"  # "GPU: Metal, Apple M2" on a Mac
    finally:
        api.stop_shared_workers()
    assert_meshes_agree(meshes, gl.generate(keys, NOISY), NOISY)
    with pytest.raises(RuntimeError, match="no OpenGL 4.3 compute"):
        ChunkWorker("opengl").start()


def test_without_either_gpu_path_the_cpu_says_why(monkeypatch):
    no_gl(monkeypatch)
    no_wgpu(monkeypatch)
    with ChunkWorker("auto") as worker:
        assert worker.fallback_reason == "no OpenGL 4.3 compute (test); no WebGPU adapter (test)"
        assert worker.backend_name == ReferenceBackend().name
    for forced in ("gpu", "wgpu"):
        with pytest.raises(RuntimeError, match="no WebGPU adapter"):
            ChunkWorker(forced).start()


def test_each_backend_can_be_forced_and_a_bad_choice_is_named(wgpu_backend, monkeypatch):
    with ChunkWorker("wgpu") as worker:
        assert worker.backend_name == wgpu_backend.name
    with ChunkWorker("opengl") as worker:
        assert worker.backend_name.startswith("OpenGL, ")
    with pytest.raises(ValueError, match="backend must be one of"):
        api.configure("metal")
    monkeypatch.setenv("VOXEL_PLANETS_BACKEND", "vulkan")
    with pytest.raises(ValueError, match="VOXEL_PLANETS_BACKEND"):
        ChunkWorker("auto")


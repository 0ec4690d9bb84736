"""The pass pipeline every GPU backend runs: eight compute passes per batch on a moderngl-shaped
context (OpenGL's own, gl_backend.py, or WebGPU's, wgpu_backend.py), one sync and readback.

Passes (shaders in gpu/shaders/): density (the surface samples, and their inside bits packed per row)
-> apron (the apron samples normals read) -> classify (per row of samples; signs packs the inside bits
of chunks whose density came from the cache instead) -> group_offsets (per chunk) -> offsets (per
batch) -> compact (work lists) -> emit_vertices and emit_triangles (indirect dispatch, one invocation
per output item). Chunks with faces that meet a coarser chunk also get Transvoxel transition cells:
transition_count (before offsets) and transition_emit (after the emit passes), one work group per
chunk, into output buffers of their own; a batch without them leaves those passes out.
Density grids stay cached on the GPU for the most recent chunks (DENSITY_CACHE_CHUNKS), so a chunk
rebuilt because a neighbour changed level, or coming back into view, skips the density pass, which is
most of the cost. The prefix sums
run in a fixed order (no atomics), so output is deterministic; only the compacted vertices and indices
come back. Every method must run on the thread that created the context (gpu/worker.py owns it).
"""

from __future__ import annotations

import time
from collections import OrderedDict
from collections.abc import Callable, Sequence

import numpy as np

from ..core.chunks import ChunkKey, chunk_origin, chunk_step
from ..core.edits import touching
from ..core.settings import PlanetSettings
from . import native_gl
from .batch_output import META_HEADER, BatchStats, split_meshes
from .block_packing import (
    EDIT_RECORD_INTS,
    edit_digest,
    pack_edit_records,
    pack_tables,
    pack_transition_tables,
    packed_params,
)
from .density_cache import DENSITY_CACHE_CHUNKS, DensityCache
from .dispatch import Dispatch
from .gl_context import GlUnavailable, runs_on_cpu
from .layout import FLOATS_PER_VERTEX, GRID, GRID_POINTS, GRID_ROWS, ROWS, SAMPLE_COUNT, SAMPLES
from .mesh import ChunkMesh
from .noise_params import SHELL_SKIP_STEPS, noise_params
from .reference import check_transitions, without_covered
from .reference_transvoxel import COARSE_SLOTS
from .shader_constants import (
    EDITS_STORAGE,
    EDITS_UNIFORM,
    GROUP_SIZE,
    MAX_EDIT_CHUNKS,
    SPAN_BITS,
    STORAGE_BINDINGS,
    UNIFORM_BINDINGS,
)
from .shader_source import ShaderSource

PASSES = ("density", "apron", "signs", "classify", "group_offsets", "transition_count", "offsets", "compact",
          "emit_vertices", "emit_triangles", "transition_emit")
# Work-group size of the per-sample passes. Large groups matter on llvmpipe, which pays a fixed cost per
# work group; on GPUs 256 is a good size too.
LOCAL_SIZE = 64
# Sample rows per work group of the density pass (density.comp lists the samples that need the noise
# per work group). On a CPU driver a barrier costs much and lanes are few: half a chunk a group (its list
# fits WebGPU's 16 KB of work-group memory). A GPU needs many groups in flight: one z layer a group.
CPU_SLICE_ROWS = 9 * SAMPLES
GPU_SLICE_ROWS = SAMPLES
INITIAL_VERTICES_PER_CHUNK = 1024
INITIAL_TRIANGLES_PER_CHUNK = 2048
INITIAL_TRANSITION_VERTICES_PER_CHUNK = 64
INITIAL_TRANSITION_TRIANGLES_PER_CHUNK = 192
# Scratch memory one chunk needs on the GPU besides its output: densities, edge map, cell offsets,
# coarse-edge slots of the transition cells.
SCRATCH_BYTES_PER_CHUNK = 4 * (GRID_POINTS + GRID_ROWS + 2 * SAMPLE_COUNT + 4 * ROWS + COARSE_SLOTS) + 68


def _no_wait() -> None:
    pass


class ComputePasses(DensityCache, Dispatch):
    """The passes on `ctx`, which the backend owns from here on (close() releases it)."""

    def __init__(self, ctx, vertices_per_chunk=INITIAL_VERTICES_PER_CHUNK,
                 triangles_per_chunk=INITIAL_TRIANGLES_PER_CHUNK, density_cache_chunks=DENSITY_CACHE_CHUNKS,
                 shell_skip_steps: int | None = SHELL_SKIP_STEPS, slice_rows: int | None = None):
        # None evaluates the noise at every sample (tests and benchmarks compare against it).
        self._shell_skip_steps = -1 if shell_skip_steps is None else int(shell_skip_steps)
        self.ctx = ctx
        # slice_rows: sample rows per work group of the density pass (None: what suits the device).
        self._slice_rows = int(slice_rows or (CPU_SLICE_ROWS if runs_on_cpu(self.ctx.info) else GPU_SLICE_ROWS))
        if not 0 < self._slice_rows <= ROWS:
            raise ValueError(f"slice_rows must be in 1..{ROWS}, got {self._slice_rows}")
        block = int(self.ctx.info.get("GL_MAX_UNIFORM_BLOCK_SIZE") or 16384)
        self._max_uniform_edits = min(block, 65536) // (4 * EDIT_RECORD_INTS)
        self.name = self.ctx.info.get("GL_RENDERER", "unknown")  # the backend names it for the panel
        self._programs = {}
        self._buffers: dict[str, object] = {}
        self._tables = self._params = self._transition_tables = None
        self._density_variants: dict[tuple[int, int], object] = {}
        self._layer_flags = 0
        self._well_shaped = 1
        self._batch_edits = 0  # the EDITS variant the uploaded batch needs (0: no chunk has an edit)
        # (settings id, key, digest of the edits that touch it) -> slot, least recent first: planets with
        # other settings (several in one scene share this worker) keep their grids side by side, and an
        # edit misses the cache in exactly the chunks it touches.
        self._cached: OrderedDict[tuple[int, ChunkKey, bytes], int] = OrderedDict()
        self._settings_ids: dict[bytes, int] = {}
        self._cache_capacity = density_cache_chunks
        with self.ctx:
            for name in PASSES:
                try:
                    self._programs[name] = self._compile(name, LAYER_FLAGS=0)
                except GlUnavailable:
                    self._release_all()
                    self.ctx.release()
                    raise
            self._tables = self.ctx.buffer(pack_tables())
            self._transition_tables = self.ctx.buffer(pack_transition_tables())
            self._params = self.ctx.buffer(reserve=4096)
        self._vertices_per_chunk = vertices_per_chunk
        self._triangles_per_chunk = triangles_per_chunk
        self.native = native_gl.load() if self.ctx.info.get("GL_VENDOR") else None
        self.last = BatchStats()
        self.profile = False  # sync after the density pass to time the stages apart (benchmarks)
        # Called before a batch's Python steps (its set-up, splitting the readback into meshes): the
        # worker waits there while Blender's main thread works a timed tick (ChunkWorker.main_thread_busy).
        self.take_turn: Callable[[], None] = _no_wait

    def _compile(self, name: str, **defines):
        source = ShaderSource(f"{name}.comp", {"LOCAL_SIZE": LOCAL_SIZE, "SHELL_SKIP_STEPS": self._shell_skip_steps,
                                               "SLICE_ROWS": self._slice_rows,
                                               "EDITS": 0, "MAX_UNIFORM_EDITS": self._max_uniform_edits,
                                               **defines})
        try:
            return self.ctx.compute_shader(source.text)
        except Exception as exc:
            raise GlUnavailable(f"{name}.comp failed to compile: {source.describe_error(str(exc))}") from exc

    def _density_programs(self, flags: int, edits: int = 0):
        """The density and apron passes compiled for this combination of terrain layers, with the edit
        code or without (compiled on first use)."""
        if flags == 0 and not edits:
            return self._programs["density"], self._programs["apron"]
        if (flags, edits) not in self._density_variants:
            self._density_variants[flags, edits] = tuple(self._compile(name, LAYER_FLAGS=flags, EDITS=edits)
                                                         for name in ("density", "apron"))
        return self._density_variants[flags, edits]

    # -- buffers ---------------------------------------------------------------------------------
    def _buffer(self, name: str, nbytes: int):
        """A buffer of at least nbytes, reused across batches, grown (never shrunk) on demand."""
        buf = self._buffers.get(name)
        if buf is None or buf.size < nbytes:
            if buf is not None:
                buf.release()
            buf = self.ctx.buffer(reserve=max(nbytes, 16))
            self._buffers[name] = buf
        return buf

    def _storage(self, name: str, nbytes: int):
        """_buffer(name, nbytes), bound at the storage binding its shaders declare for it."""
        buf = self._buffer(name, nbytes)
        buf.bind_to_storage_buffer(STORAGE_BINDINGS[name])
        return buf

    def close(self) -> None:
        if self.ctx is None:
            return
        with self.ctx:
            self._release_all()
        self.ctx.release()
        self.ctx = None

    def _release_all(self) -> None:
        for buf in list(self._buffers.values()):
            buf.release()
        self._buffers.clear()
        for attr in ("_tables", "_params", "_transition_tables"):
            if getattr(self, attr, None) is not None:
                getattr(self, attr).release()
                setattr(self, attr, None)
        for prog in [*self._programs.values(), *(p for pair in self._density_variants.values() for p in pair)]:
            prog.release()
        self._programs.clear()
        self._density_variants.clear()

    # -- generation ------------------------------------------------------------------------------
    def generate(self, keys: Sequence[ChunkKey], planet: PlanetSettings, batch_chunks: int = 64,
                 transitions: Sequence[int] | None = None):
        masks = check_transitions(keys, transitions)
        meshes, todo = without_covered(keys, planet, masks)  # chunks a raise fills or a dig empties: no work
        for start in range(0, len(todo), batch_chunks):
            part = todo[start:start + batch_chunks]
            made = self.generate_batch([keys[i] for i in part], planet, [masks[i] for i in part])
            for i, mesh in zip(part, made):
                meshes[i] = mesh
        return meshes

    def generate_batch(self, keys: Sequence[ChunkKey], planet: PlanetSettings,
                       transitions: Sequence[int] | None = None) -> list[ChunkMesh]:
        """Density and meshing for up to a batch of chunks: one sync, one readback."""
        if not keys:
            return []
        masks = check_transitions(keys, transitions)
        self.take_turn()
        t0 = time.perf_counter()
        with self.ctx:  # current for this call only: several backends may share a thread in tests
            settings = self._settings_ids.setdefault(packed_params(planet), len(self._settings_ids))
            touched = touching(keys, planet.edits, planet.voxel_size)
            cache_keys = [(settings, k, edit_digest(planet.edits, t)) for k, t in zip(keys, touched)]
            # Chunks without a cached density first: the density pass runs over those alone.
            order = sorted(range(len(keys)), key=lambda i: cache_keys[i] in self._cached)
            keys_in, masks_in = [keys[i] for i in order], [masks[i] for i in order]
            missing = sum(1 for i in order if cache_keys[i] not in self._cached)
            self._upload(keys_in, planet, masks_in, [touched[i] for i in order[:missing]])
            if missing:
                self._run_density(missing)
            self._exchange_cache([cache_keys[i] for i in order], missing)
            density_s = 0.0
            if self.profile:
                self._finish()
                density_s = time.perf_counter() - t0
            meshes_in = self._mesh(keys_in, planet, masks_in, t0, signed=missing)
            self.last.density_s = density_s
            self.last.mesh_s = self.last.total_s - density_s if self.profile else 0.0
            self.last.cached = len(keys) - missing
            meshes: list[ChunkMesh] = [None] * len(keys)  # type: ignore[list-item]
            for i, mesh in zip(order, meshes_in):
                meshes[i] = mesh
            return meshes

    def density_grids(self, keys: Sequence[ChunkKey], planet: PlanetSettings) -> np.ndarray:
        """The density and apron passes alone, read back as float32 [chunk, z, y, x] grids (tests, benchmarks)."""
        with self.ctx:
            self._upload(keys, planet, touched=touching(keys, planet.edits, planet.voxel_size))
            self._run_density(len(keys))
            raw = self._buffers["density"].read(size=len(keys) * GRID_POINTS * 4)
        return np.frombuffer(raw, dtype="<f4").reshape(len(keys), GRID, GRID, GRID).copy()

    def _run_density(self, n: int) -> None:
        """The surface samples of the batch's first n chunks, then the apron samples normals read."""
        density, apron = self._density_programs(self._layer_flags, self._batch_edits)
        if self._shell_skip_steps >= 0:  # the apron samples no normal reads stay 0 (apron.comp)
            self._buffers["density"].clear(size=n * GRID_POINTS * 4)
        self._run(density, -(-ROWS // self._slice_rows), n, 1)  # packs the surface rows' inside bits too
        self._barrier()
        self._run(apron, n, 1, 1)
        self._barrier()

    def _run_signs(self, first: int, end: int) -> None:
        """Pack the inside bits of chunks first..end-1: apron samples are 0 then, or already set; the
        meshing passes mask the apron's bits, so either is right."""
        if end > first:
            self._set(self._programs["signs"], first_chunk=first)
            self._run(self._programs["signs"], -(-GRID_ROWS // LOCAL_SIZE), end - first, 1)
            self._barrier()

    def _upload(self, keys: Sequence[ChunkKey], planet: PlanetSettings, masks: Sequence[int] | None = None,
                touched: Sequence[np.ndarray] = ()) -> None:
        """The batch's inputs. touched: the edit indices (core.edits.touching) of the first chunks, the
        ones the density pass computes."""
        n = len(keys)
        params = noise_params(planet.base)
        self._params.write(packed_params(planet))
        self._layer_flags = params.flags
        self._well_shaped = int(planet.well_shaped_triangles)
        info = np.array([(*chunk_origin(k), chunk_step(k)) for k in keys], dtype=np.int64)
        if np.abs(info).max() >= 2**31:
            raise ValueError("chunk origin outside the int32 lattice the GPU addresses")
        chunks = self._buffer("chunks", n * 16)
        chunks.write(info.astype("<i4").tobytes())
        self._params.bind_to_uniform_block(UNIFORM_BINDINGS["params"])
        chunks.bind_to_storage_buffer(STORAGE_BINDINGS["chunks"])
        self._storage("density", n * GRID_POINTS * 4)
        self._storage("signs", n * GRID_ROWS * 4)
        self._storage("sample_info", n * SAMPLE_COUNT * 4)
        self._storage("row_sums", n * ROWS * 16)
        self._storage("meta", META_HEADER + n * 32)
        self._tables.bind_to_uniform_block(UNIFORM_BINDINGS["tables"])
        self._storage("sample_first", n * SAMPLE_COUNT * 4)
        transition_masks = self._buffer("transition_masks", n * 4)
        transition_masks.write(np.array(masks or [0] * n, dtype="<u4").tobytes())
        transition_masks.bind_to_storage_buffer(STORAGE_BINDINGS["transition_masks"])
        self._storage("transition_meta", 16 + n * 32)
        self._storage("transition_slots", n * COARSE_SLOTS * 4)
        self._storage("transition_vertex_slots", n * COARSE_SLOTS * 4)
        self._transition_tables.bind_to_storage_buffer(STORAGE_BINDINGS["transition_tables"])
        self._upload_edits(keys, planet, touched)

    def _upload_edits(self, keys: Sequence[ChunkKey], planet: PlanetSettings, touched: Sequence[np.ndarray]) -> None:
        """The records of the edits the batch's chunks touch (only those, renumbered), the chunks' index
        lists one after the other, and per chunk (a uniform block: llvmpipe loads those fast) its
        (first, count) range of them, the span of samples (grid offsets) their boxes reach and that span
        grown by the shell skip's margin: a sample outside a span skips the edit loop it bounds, which
        would leave it as it is anyway."""
        counts = np.array([len(t) for t in touched], dtype=np.int64)
        if not counts.sum():
            self._batch_edits = 0
            return
        indices = np.concatenate(list(touched))
        packed = pack_edit_records(planet.edits, planet.voxel_size)
        if len(touched) > MAX_EDIT_CHUNKS:
            raise ValueError(f"a batch of {len(touched)} chunks is more than the {MAX_EDIT_CHUNKS} edits allow")
        ranges = np.zeros((MAX_EDIT_CHUNKS, 4), dtype="<i4")
        ranges[:len(touched), 0], ranges[:len(touched), 1] = np.cumsum(counts) - counts, counts
        lo, hi = planet.edits.bounds_for(planet.voxel_size)
        shifts = np.arange(6) * SPAN_BITS
        for c, (key, t) in enumerate(zip(keys, touched)):
            if not len(t):
                continue
            origin, step = np.array(chunk_origin(key), dtype=np.float64), float(chunk_step(key))
            for at, margin in ((2, 0.0), (3, max(self._shell_skip_steps, 0) * step)):  # the edits', the skip's
                first = np.floor((lo[t].min(axis=0) / planet.voxel_size - margin - origin) / step) - 1
                last = np.ceil((hi[t].max(axis=0) / planet.voxel_size + margin - origin) / step) + 1
                span = np.clip(np.concatenate([first, last]), -1, GRID - 2).astype(np.int64) + 1
                ranges[c, at] = int((span << shifts).sum())
        block = self._buffer("edit_chunks", ranges.nbytes)
        block.write(ranges.tobytes())
        block.bind_to_uniform_block(UNIFORM_BINDINGS["edit_chunks"])
        if len(indices) <= self._max_uniform_edits:  # each chunk's records in order, repeated as needed
            self._batch_edits = EDITS_UNIFORM
            block = self._buffer("edit_block", self._max_uniform_edits * packed.shape[1] * 4)
            block.write(packed[indices].tobytes())
            block.bind_to_uniform_block(UNIFORM_BINDINGS["edit_block"])
        else:  # each touched record once, and the chunks' lists of indices into them
            self._batch_edits = EDITS_STORAGE
            used, local = np.unique(indices, return_inverse=True)
            self._storage("edits", len(used) * packed.shape[1] * 4).write(packed[used].tobytes())
            self._storage("edit_indices", len(indices) * 4).write(local.astype("<i4").tobytes())

    def _mesh(self, keys: Sequence[ChunkKey], planet: PlanetSettings, masks: Sequence[int],
              t0: float, signed: int = 0) -> list[ChunkMesh]:
        """Marching cubes and transition cells over the batch's finished densities, then one readback.
        signed: the first chunks, whose inside bits the density pass has packed already."""
        n = len(keys)
        transitions = any(masks)  # else the transition passes are left out (their code costs on llvmpipe)
        self._count(n, signed, transitions)
        stats = BatchStats(chunks=n)
        totals, header, transition_header = self._emit_until_it_fits(n, stats, transitions)
        t1 = time.perf_counter()
        output = self._read_output(totals, any(masks))
        t2 = time.perf_counter()
        self.take_turn()
        meshes = split_meshes(keys, masks, planet, output, header, transition_header)
        stats.gpu_s, stats.readback_s, stats.total_s = t1 - t0, t2 - t1, time.perf_counter() - t0
        stats.vertices, stats.triangles = totals[0], totals[1]
        self.last = stats
        return meshes

    def _count(self, n: int, signed: int = 0, transitions: bool = True) -> None:
        """Signs (of the chunks from `signed` on), per-row classification and per-chunk totals (regular
        and transition cells: none without transitions)."""
        p = self._programs
        self._run_signs(signed, n)
        self._run(p["classify"], -(-ROWS // LOCAL_SIZE), n, 1)
        self._barrier()
        self._set(p["group_offsets"], chunk_count=n)
        self._run(p["group_offsets"], -(-n // GROUP_SIZE), 1, 1)
        if transitions:
            self._set(p["transition_count"], chunk_count=n)
            self._run(p["transition_count"], n, 1, 1)  # one work group per chunk
        else:
            self._buffers["transition_meta"].clear(size=16 + n * 32)  # every chunk's counts are 0
        self._barrier()

    def _emit_until_it_fits(self, n: int, stats: BatchStats, transitions: bool = True):
        """Offsets, compaction and the emit passes into the output buffers; when the batch overflows
        them, grow them to what it needs (with headroom) and emit again, never truncating.
        Returns ((vertices, triangles, transition vertices, transition triangles), the two headers)."""
        p = self._programs
        meta, transition_meta = self._buffers["meta"], self._buffers["transition_meta"]
        vcap = max(self._vertices_per_chunk * n, self._buffer_items("vertices", FLOATS_PER_VERTEX * 4))
        tcap = max(self._triangles_per_chunk * n, self._buffer_items("indices", 12))
        tvcap = max(INITIAL_TRANSITION_VERTICES_PER_CHUNK * n,
                    self._buffer_items("transition_vertices", FLOATS_PER_VERTEX * 4))
        ttcap = max(INITIAL_TRANSITION_TRIANGLES_PER_CHUNK * n, self._buffer_items("transition_indices", 12))
        row_groups = -(-ROWS // LOCAL_SIZE)
        while True:
            self._storage("vertices", vcap * FLOATS_PER_VERTEX * 4)
            self._storage("indices", tcap * 12)
            self._storage("transition_vertices", tvcap * FLOATS_PER_VERTEX * 4)
            self._storage("transition_indices", ttcap * 12)
            self._storage("vertex_items", vcap * 8)
            self._storage("cell_items", tcap * 16)
            caps = {"vertex_capacity": vcap, "triangle_capacity": tcap}
            self._set(p["offsets"], chunk_count=n, transition_vertex_capacity=tvcap,
                      transition_triangle_capacity=ttcap, **caps)
            self._run(p["offsets"], 1, 1, 1)
            self._barrier()
            self._set(p["compact"], **caps)
            self._run(p["compact"], row_groups, n, 1)
            self._barrier()
            self._set(p["emit_vertices"], well_shaped=self._well_shaped, **caps)
            self._run_indirect(p["emit_vertices"], meta, 16)
            self._set(p["emit_triangles"], **caps)
            self._run_indirect(p["emit_triangles"], meta, 32)
            if transitions:
                self._set(p["transition_emit"], chunk_count=n, well_shaped=self._well_shaped)
                self._run(p["transition_emit"], n, 1, 1)
            self._barrier()
            self._finish()  # wait here with the GIL released, so the reads below do not stall
            header = np.frombuffer(meta.read(size=META_HEADER + n * 32), dtype="<u4")
            transition_header = np.frombuffer(transition_meta.read(size=16 + n * 32), dtype="<u4")
            totals = (int(header[0]), int(header[1]), int(transition_header[0]), int(transition_header[1]))
            if not header[2]:  # the overflow flag
                return totals, header, transition_header
            stats.reruns += 1
            vcap = max(vcap, int(totals[0] * 1.25) + 64)
            tcap = max(tcap, int(totals[1] * 1.25) + 64)
            tvcap = max(tvcap, int(totals[2] * 1.25) + 64)
            ttcap = max(ttcap, int(totals[3] * 1.25) + 64)

    def _read_output(self, totals, with_edges: bool):
        """The batch's compacted output: (vertices, triangles, the edge of each vertex or None,
        transition vertices, transition triangles), as arrays of whole rows."""
        total_v, total_t, total_tv, total_tt = totals
        buffers = self._buffers
        vdata = np.frombuffer(buffers["vertices"].read(size=max(total_v, 1) * FLOATS_PER_VERTEX * 4), dtype="<f4")
        idata = np.frombuffer(buffers["indices"].read(size=max(total_t, 1) * 12), dtype="<u4")
        edges = None
        if with_edges:  # which edge each vertex came from: secondary positions hide it (ChunkMesh)
            raw = buffers["vertex_items"].read(size=max(total_v, 1) * 8)
            edges = np.frombuffer(raw, dtype="<u4").reshape(-1, 2)[:total_v, 1]
        if total_tv or total_tt:
            tvdata = np.frombuffer(buffers["transition_vertices"].read(size=max(total_tv, 1) * FLOATS_PER_VERTEX * 4),
                                   dtype="<f4")
            tidata = np.frombuffer(buffers["transition_indices"].read(size=max(total_tt, 1) * 12), dtype="<u4")
        else:
            tvdata = tidata = np.zeros(0, dtype="<f4")
        return (vdata[: total_v * FLOATS_PER_VERTEX].reshape(-1, FLOATS_PER_VERTEX),
                idata[: total_t * 3].reshape(-1, 3),
                edges,
                tvdata[: total_tv * FLOATS_PER_VERTEX].reshape(-1, FLOATS_PER_VERTEX),
                tidata.view("<u4")[: total_tt * 3].reshape(-1, 3))

    def _buffer_items(self, name: str, item_bytes: int) -> int:
        buf = self._buffers.get(name)
        return buf.size // item_bytes if buf is not None else 0

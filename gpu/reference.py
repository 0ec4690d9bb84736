"""The numpy backend: the test oracle and the fallback where GL 4.3 compute is missing.

The fallback uses every core: chunks go to a thread pool in groups, and each group's density is two
numpy evaluations over all its samples (the surface samples, then the apron samples normals read), as
is the marching cubes of its chunks without transition cells. numpy releases the GIL inside an
operation, so threads run in parallel only where operations are long: over one chunk's samples two
threads are slower than one, over groups of chunks they gain about what two processes gain
(docs/performance.md, Chunks, has the figures by group size). Every sample
is a pure function of its lattice point and every cell of its corners, so the grouping changes no
bit."""

from __future__ import annotations

import os
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from ..core.chunks import MASK_BITS, TRANSITION_FACE_BITS, ChunkKey, chunk_origin, chunk_origin_array, chunk_step
from ..core.edits import covered, touching
from ..core.settings import PlanetSettings
from .allocator import keep_freed_memory
from .layout import GRID
from .mesh import ChunkMesh
from .noise_params import SHELL_SKIP_STEPS, noise_params
from .reference_density import density
from .reference_edits import apply_edits, near_edits
from .reference_mc import chunk_mesh_arrays, group_mesh_arrays
from .reference_transvoxel import sibling_faces

_OFFSETS = np.stack(
    np.meshgrid(np.arange(GRID), np.arange(GRID), np.arange(GRID), indexing="ij")[::-1], axis=-1
).astype(np.int64) - 1  # [z, y, x] -> (x, y, z) sample offsets, apron at -1 and 17
_SURFACE = (slice(1, -1),) * 3  # the surface samples 0..16 of a grid, the apron around them


# Chunks per density evaluation: long enough operations for threads to overlap. Groups grow from
# MIN_GROUP_CHUNKS towards GROUP_CHUNKS while that still leaves a group for every thread: longer
# groups run faster (docs/performance.md, CPU fallback groups), since threads on shorter operations
# trade the GIL more often.
MIN_GROUP_CHUNKS, GROUP_CHUNKS = 16, 32


def group_chunks(chunks: int, threads: int) -> int:
    """Chunks per group for `chunks` chunks on `threads` threads (see GROUP_CHUNKS)."""
    return max(MIN_GROUP_CHUNKS, min(GROUP_CHUNKS, -(-chunks // threads)))


def cpu_threads() -> int:
    """The cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # macOS, Windows
        return os.cpu_count() or 1


def _shell(lattice: np.ndarray, steps, params, skip_steps: int):
    """(grid with each sample's distance to the shell that holds all surface, the samples near it,
    those above it) for lattice points [..., 3] of chunks with sample step `steps` (broadcast)."""
    g = lattice.astype(np.float64) * params.voxel_size
    r = np.sqrt(g[..., 0] * g[..., 0] + g[..., 1] * g[..., 1] + g[..., 2] * g[..., 2])
    margin = float(skip_steps) * steps * params.voxel_size
    above, below = r > params.outer_radius + margin, r < params.inner_radius - margin
    grid = np.where(above, r - params.outer_radius, r - params.inner_radius).astype(np.float32)
    return grid, ~(above | below), above


def apron_read(inside: np.ndarray) -> np.ndarray:
    """Which apron samples of (..., GRID, GRID, GRID) grids a normal may read, from the inside bits of
    their surface samples (..., SAMPLES, SAMPLES, SAMPLES) [z, y, x]. A normal is the central-difference
    gradient at both ends of a crossed edge, one step long for the regular cells and two along a
    transition face for the coarse ones; so the apron sample beyond a face sample is read only where a
    sample one or two steps from the face sample, along any axis, has the other sign. apron.comp
    computes these alone (about a tenth of the apron's faces) and leaves every other apron sample 0,
    which no vertex reads; _with_apron does the same."""
    ends = np.zeros_like(inside)  # surface samples that end an edge a vertex may lie on
    for axis in (-1, -2, -3):
        for steps in (1, 2):
            low, high = [slice(None)] * inside.ndim, [slice(None)] * inside.ndim
            low[axis], high[axis] = slice(0, -steps), slice(steps, None)
            differ = inside[tuple(low)] != inside[tuple(high)]
            ends[tuple(low)] |= differ
            ends[tuple(high)] |= differ
    read = np.zeros(inside.shape[:-3] + (GRID, GRID, GRID), dtype=bool)
    inner = slice(1, -1)
    for side, face in ((0, 0), (-1, -1)):  # the near and the far face of each axis
        read[..., side, inner, inner] = ends[..., face, :, :]
        read[..., inner, side, inner] = ends[..., :, face, :]
        read[..., inner, inner, side] = ends[..., :, :, face]
    return read


def _with_apron(surface: np.ndarray, lattice: np.ndarray, values) -> np.ndarray:
    """Grids (..., GRID, GRID, GRID) from their surface samples: values(mask) gives the samples of
    `lattice` (the grids' lattice points [..., 3]) where mask is set, for the apron samples normals read
    (apron_read); every other apron sample is 0."""
    pad = [(0, 0)] * (surface.ndim - 3) + [(1, 1)] * 3
    grid = np.pad(surface, pad)
    read = apron_read(surface < 0)
    if read.any():
        grid[read] = values(read)
    return grid


def _noise_where_near(lattice: np.ndarray, steps, params) -> np.ndarray:
    """Samples at lattice points [..., 3] of unedited chunks with sample step `steps` (broadcast): the
    noise within the shell's margin, the distance to the shell beyond it."""
    grid, near, _ = _shell(lattice, steps, params, SHELL_SKIP_STEPS)
    if near.any():
        grid[near] = density(lattice[near], params)
    return grid


def density_grids(keys: Sequence[ChunkKey], planet: PlanetSettings, params=None) -> np.ndarray:
    """(len(keys), GRID, GRID, GRID) samples of chunks no edit touches, in one evaluation: the values
    density_grid gives each."""
    params = params or noise_params(planet)
    origins = np.array([chunk_origin(k) for k in keys], dtype=np.int64).reshape(-1, 1, 1, 1, 3)
    steps = np.array([chunk_step(k) for k in keys], dtype=np.int64).reshape(-1, 1, 1, 1, 1)
    lattice = origins + _OFFSETS * steps
    step_of = steps[..., 0].astype(np.float64)
    surface = _noise_where_near(lattice[(slice(None), *_SURFACE)], step_of, params)
    every_step = np.broadcast_to(step_of, lattice.shape[:-1])
    return _with_apron(surface, lattice, lambda read: _noise_where_near(lattice[read], every_step[read], params))


def density_grid(key: ChunkKey, planet: PlanetSettings, params=None,
                 skip_steps: int | None = SHELL_SKIP_STEPS) -> np.ndarray:
    """The chunk's GRID**3 samples [z, y, x] (float32), apron included. Samples more than skip_steps
    sample steps outside the shell that holds all surface get their distance to it instead of the noise,
    as density.comp does (see noise_params.SHELL_SKIP_STEPS), and only the apron samples normals read
    are computed (apron_read); None evaluates every sample: the field itself."""
    params = params or noise_params(planet)
    edits = touching([key], planet.edits, planet.voxel_size)[0]
    if skip_steps == SHELL_SKIP_STEPS and not len(edits):
        return density_grids([key], planet, params)[0]
    step = chunk_step(key)
    lattice = chunk_origin_array(key) + _OFFSETS * step
    records = planet.edits.records(planet.voxel_size) if len(edits) else None

    def values(points: np.ndarray) -> np.ndarray:
        near = None
        if skip_steps is None:
            grid = density(points, params)
        else:
            grid, near, above = _shell(points, float(step), params, skip_steps)
            if len(edits):  # edits reach outside the band: so does the noise, near their boxes
                near |= near_edits(points, records, edits, planet.voxel_size, skip_steps * step, above)
            if near.any():
                grid[near] = density(points[near], params)
        if len(edits) and near is None:
            grid = apply_edits(points, grid, records, edits, planet.voxel_size)
        elif len(edits):  # a skipped sample keeps the band's distance, as density.comp returns it
            grid[near] = apply_edits(points[near], grid[near], records, edits, planet.voxel_size)
        return grid

    if skip_steps is None:
        return values(lattice)
    return _with_apron(values(lattice[_SURFACE]), lattice, lambda read: values(lattice[read]))


def without_covered(keys: Sequence[ChunkKey], planet: PlanetSettings, masks: list[int]) -> tuple[list, list[int]]:
    """(meshes with the empty ones of chunks an edit wholly fills or empties already in, the indices
    of the keys still to generate): such a chunk has no surface whatever the terrain (edits.covered)."""
    full = covered(keys, planet.edits, planet.voxel_size)
    meshes = [ChunkMesh.empty(k, planet.voxel_size, m) if c else None for k, m, c in zip(keys, masks, full)]
    return meshes, [i for i, c in enumerate(full) if not c]


def check_transitions(keys: Sequence[ChunkKey], transitions: Sequence[int] | None) -> list[int]:
    """The per-key transition masks (all 0 when None), validated."""
    if transitions is None:
        return [0] * len(keys)
    masks = [int(m) for m in transitions]
    if len(masks) != len(keys):
        raise ValueError(f"{len(masks)} transition masks for {len(keys)} chunk keys")
    if any(not 0 <= m < 1 << MASK_BITS or (m and not m & TRANSITION_FACE_BITS) for m in masks):
        raise ValueError("transition masks are lod.transition_masks' (six face bits, then agreement bits)")
    return masks


class ReferenceBackend:
    # Meshes that agree bit for bit share disk cache entries (chunk_cache.py): this backend's and OpenGL's.
    cache_family = "exact"
    def __init__(self, threads: int | None = None) -> None:
        """threads: how many chunk groups run at once (None: every core)."""
        self.threads = cpu_threads() if threads is None else threads
        if self.threads < 1:
            raise ValueError(f"threads must be at least 1, got {self.threads}")
        self.name = f"CPU (numpy reference, {self.threads} thread{'s' if self.threads > 1 else ''})"
        keep_freed_memory()  # twice as fast on glibc (gpu/allocator.py)

    def generate(self, keys: Sequence[ChunkKey], planet: PlanetSettings, batch_chunks: int = 64,
                 transitions: Sequence[int] | None = None):
        params = noise_params(planet)
        masks = check_transitions(keys, transitions)
        meshes, todo = without_covered(keys, planet, masks)
        edited = touching([keys[i] for i in todo], planet.edits, planet.voxel_size)
        plain = [i for i, e in zip(todo, edited) if not len(e)]
        size = group_chunks(len(plain), self.threads)
        groups = [plain[g : g + size] for g in range(0, len(plain), size)]
        groups += [[i] for i, e in zip(todo, edited) if len(e)]  # edits: each chunk with its own records

        def run(group: list[int]) -> list[tuple[int, ChunkMesh]]:
            group_keys = [keys[i] for i in group]
            if len(group) == 1:
                grids = [density_grid(group_keys[0], planet, params)]
            else:
                grids = density_grids(group_keys, planet, params)
            plain = [n for n, i in enumerate(group) if not masks[i]]  # no transition cells: meshed at once
            out = [(i, self._mesh(keys[i], masks[i], grids[n], planet)) for n, i in enumerate(group) if masks[i]]
            if plain:
                arrays = group_mesh_arrays(np.asarray(grids)[plain], [planet.voxel_size * chunk_step(keys[group[n]])
                                                                       for n in plain], planet.well_shaped_triangles)
                out += [(group[n], ChunkMesh(keys[group[n]], planet.voxel_size, pos, nrm, tri, 0, 0, None))
                        for n, (pos, nrm, tri) in zip(plain, arrays)]
            return out

        if self.threads == 1 or len(groups) < 2:
            done = [run(g) for g in groups]
        else:
            with ThreadPoolExecutor(min(self.threads, len(groups)), thread_name_prefix="voxel-planets-cpu") as pool:
                done = list(pool.map(run, groups))
        for part in done:
            for i, mesh in part:
                meshes[i] = mesh
        return meshes

    @staticmethod
    def _mesh(key: ChunkKey, mask: int, grid: np.ndarray, planet: PlanetSettings) -> ChunkMesh:
        pos, nrm, tri, coarse, edges = chunk_mesh_arrays(grid, planet.voxel_size * chunk_step(key), mask,
                                                         sibling_faces(key), planet.well_shaped_triangles)
        return ChunkMesh(key, planet.voxel_size, pos, nrm, tri, mask, coarse, edges if mask else None)

    def close(self) -> None:
        pass

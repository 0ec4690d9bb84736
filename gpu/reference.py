"""The numpy backend: the test oracle and the fallback where GL 4.3 compute is missing."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..core.chunks import MASK_BITS, TRANSITION_FACE_BITS, ChunkKey
from ..core.edits import covered, touching
from ..core.settings import PlanetSettings
from .layout import GRID
from .mesh import ChunkMesh
from .noise_params import SHELL_SKIP_STEPS, noise_params
from .reference_density import density
from .reference_edits import apply_edits, near_edits
from .reference_mc import chunk_mesh_arrays
from .reference_transvoxel import sibling_faces

_OFFSETS = np.stack(
    np.meshgrid(np.arange(GRID), np.arange(GRID), np.arange(GRID), indexing="ij")[::-1], axis=-1
).astype(np.int64) - 1  # [z, y, x] -> (x, y, z) sample offsets, apron at -1 and 17


def density_grid(key: ChunkKey, planet: PlanetSettings, params=None,
                 skip_steps: int | None = SHELL_SKIP_STEPS) -> np.ndarray:
    """The chunk's GRID**3 samples [z, y, x] (float32), apron included. Samples more than skip_steps
    sample steps outside the shell that holds all surface get their distance to it instead of the noise,
    as density.comp does (see noise_params.SHELL_SKIP_STEPS); None evaluates every sample."""
    params = params or noise_params(planet)
    lattice = key.origin_array() + _OFFSETS * key.step
    edits = touching([key], planet.edits, planet.voxel_size)[0]
    records = planet.edits.records(planet.voxel_size) if len(edits) else None
    near = None
    if skip_steps is None:
        grid = density(lattice, params)
    else:
        g = lattice.astype(np.float64) * params.voxel_size
        r = np.sqrt(g[..., 0] * g[..., 0] + g[..., 1] * g[..., 1] + g[..., 2] * g[..., 2])
        margin = float(skip_steps) * float(key.step) * params.voxel_size
        above, below = r > params.outer_radius + margin, r < params.inner_radius - margin
        grid = np.where(above, r - params.outer_radius, r - params.inner_radius).astype(np.float32)
        near = ~(above | below)
        if len(edits):  # edits reach outside the band: so does the noise, near their boxes
            near |= near_edits(lattice, records, edits, planet.voxel_size, skip_steps * key.step, above)
        if near.any():
            grid[near] = density(lattice[near], params)
    if len(edits) and near is None:
        grid = apply_edits(lattice, grid, records, edits, planet.voxel_size)
    elif len(edits):  # a skipped sample keeps the band's distance, as density.comp returns it
        grid[near] = apply_edits(lattice[near], grid[near], records, edits, planet.voxel_size)
    return grid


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
    name = "CPU (numpy reference)"

    def generate(self, keys: Sequence[ChunkKey], planet: PlanetSettings, batch_chunks: int = 64,
                 transitions: Sequence[int] | None = None):
        params = noise_params(planet)
        masks = check_transitions(keys, transitions)
        meshes, todo = without_covered(keys, planet, masks)
        for i in todo:
            key, mask = keys[i], masks[i]
            grid = density_grid(key, planet, params)
            pos, nrm, tri, coarse, edges = chunk_mesh_arrays(grid, planet.voxel_size * key.step, mask,
                                                             sibling_faces(key), planet.well_shaped_triangles)
            meshes[i] = ChunkMesh(key, planet.voxel_size, pos, nrm, tri, mask, coarse, edges if mask else None)
        return meshes

    def close(self) -> None:
        pass

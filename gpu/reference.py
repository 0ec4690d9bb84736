"""The numpy backend: the test oracle and the fallback where GL 4.3 compute is missing."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..core.chunks import ChunkKey
from ..core.settings import PlanetSettings
from .layout import GRID
from .mesh import ChunkMesh
from .noise_params import noise_params
from .reference_density import density
from .reference_mc import chunk_mesh_arrays
from .reference_transvoxel import sibling_faces

_OFFSETS = np.stack(
    np.meshgrid(np.arange(GRID), np.arange(GRID), np.arange(GRID), indexing="ij")[::-1], axis=-1
).astype(np.int64) - 1  # [z, y, x] -> (x, y, z) sample offsets, apron at -1 and 17


def density_grid(key: ChunkKey, planet: PlanetSettings, params=None) -> np.ndarray:
    """The chunk's GRID**3 samples [z, y, x] (float32), apron included."""
    params = params or noise_params(planet)
    lattice = key.origin_array() + _OFFSETS * key.step
    return density(lattice, params)


def check_transitions(keys: Sequence[ChunkKey], transitions: Sequence[int] | None) -> list[int]:
    """The per-key transition masks (all 0 when None), validated."""
    if transitions is None:
        return [0] * len(keys)
    masks = [int(m) for m in transitions]
    if len(masks) != len(keys):
        raise ValueError(f"{len(masks)} transition masks for {len(keys)} chunk keys")
    if any(not 0 <= m < 64 for m in masks):
        raise ValueError("transition masks are 6-bit face masks (0..63)")
    return masks


class ReferenceBackend:
    name = "CPU (numpy reference)"

    def generate(self, keys: Sequence[ChunkKey], planet: PlanetSettings, batch_chunks: int = 64,
                 transitions: Sequence[int] | None = None):
        params = noise_params(planet)
        masks = check_transitions(keys, transitions)
        meshes = []
        for key, mask in zip(keys, masks):
            grid = density_grid(key, planet, params)
            pos, nrm, tri, coarse, edges = chunk_mesh_arrays(grid, planet.voxel_size * key.step, mask,
                                                             sibling_faces(key))
            meshes.append(ChunkMesh(key, planet.voxel_size, pos, nrm, tri, mask, coarse, edges if mask else None))
        return meshes

    def close(self) -> None:
        pass

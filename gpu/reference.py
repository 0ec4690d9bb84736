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
from .reference_mc import mesh_from_grid

_OFFSETS = np.stack(
    np.meshgrid(np.arange(GRID), np.arange(GRID), np.arange(GRID), indexing="ij")[::-1], axis=-1
).astype(np.int64) - 1  # [z, y, x] -> (x, y, z) sample offsets, apron at -1 and 17


def density_grid(key: ChunkKey, planet: PlanetSettings, params=None) -> np.ndarray:
    """The chunk's GRID**3 samples [z, y, x] (float32), apron included."""
    params = params or noise_params(planet)
    lattice = key.origin_array() + _OFFSETS * key.step
    return density(lattice, params)


class ReferenceBackend:
    name = "CPU (numpy reference)"

    def generate(self, keys: Sequence[ChunkKey], planet: PlanetSettings, batch_chunks: int = 64):
        params = noise_params(planet)
        meshes = []
        for key in keys:
            grid = density_grid(key, planet, params)
            pos, nrm, tri = mesh_from_grid(grid, planet.voxel_size * key.step)
            meshes.append(ChunkMesh(key, planet.voxel_size, pos, nrm, tri))
        return meshes

    def close(self) -> None:
        pass

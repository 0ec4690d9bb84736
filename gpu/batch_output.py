"""What one batch of the pass pipeline hands back: its timing and counts (BatchStats), and its compacted
output cut into one ChunkMesh per chunk (split_meshes)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.settings import PlanetSettings
from .mesh import ChunkMesh

META_HEADER = 48  # totals, vertex_dispatch, cell_dispatch (meta.glsl)


@dataclass
class BatchStats:
    chunks: int = 0
    gpu_s: float = 0.0  # dispatch until the first read returned (includes the GPU work)
    readback_s: float = 0.0  # reading the compacted output
    total_s: float = 0.0
    reruns: int = 0  # emit passes run again after an output overflow
    density_s: float = 0.0  # density pass alone (only measured with profile=True: it adds a sync)
    mesh_s: float = 0.0  # marching-cubes passes alone, from finished densities to readback (profile=True)
    vertices: int = 0
    triangles: int = 0
    cached: int = 0  # chunks whose density came from the cache


def split_meshes(keys, masks, planet: PlanetSettings, output, header, transition_header) -> list[ChunkMesh]:
    """The batch's output cut into one ChunkMesh per chunk, by the per-chunk counts and offsets."""
    vdata, idata, items, tvdata, tidata = output
    n = len(keys)
    per_chunk = header[META_HEADER // 4 :].reshape(n, 2, 4).astype(np.int64)
    per_chunk_transition = transition_header[4:].reshape(n, 2, 4).astype(np.int64)
    meshes = []
    for key, mask, ((nv, nt, _, _), (v0, f0, _, _)), ((ntv, ntt, _, _), (tv0, tf0, _, _)) in zip(
            keys, masks, per_chunk, per_chunk_transition):
        block = vdata[v0 : v0 + nv]
        triangles = idata[f0 : f0 + nt]
        edges = items[v0 : v0 + nv].copy() if mask else None
        if mask:
            block = np.concatenate([block, tvdata[tv0 : tv0 + ntv]])
            triangles = np.concatenate([triangles, tidata[tf0 : tf0 + ntt]])
        meshes.append(ChunkMesh(key, planet.voxel_size, block[:, :3], block[:, 3:], triangles, mask,
                                int(ntv) if mask else 0, edges))
    return meshes

"""Chunk generation: density and marching cubes on the GPU, with a numpy reference backend.

    from voxel_planets.gpu import generate_chunks
    meshes = generate_chunks(keys, PlanetSettings(...))
"""

from .api import generate_chunks, shared_worker, stop_shared_workers
from .generator_settings import GeneratorSettings
from .mesh import ChunkMesh
from .worker import ChunkWorker

__all__ = ["ChunkMesh", "ChunkWorker", "GeneratorSettings", "generate_chunks", "shared_worker",
           "stop_shared_workers"]

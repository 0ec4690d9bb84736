"""Baking chunk meshes into permanent meshes, pure (no bpy): exact welding, tilings, estimates."""

from .estimate import available_memory_bytes, estimate_uniform_bake
from .tiling import refine_union, uniform_chunks
from .weld import ChunkWelder, LevelWelders, WeldedMesh, weld_chunks

__all__ = ["ChunkWelder", "LevelWelders", "WeldedMesh", "available_memory_bytes", "estimate_uniform_bake",
           "refine_union", "uniform_chunks", "weld_chunks"]

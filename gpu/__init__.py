"""Chunk generation: density and marching cubes on the GPU, with a numpy reference backend."""

"""Sizes of one chunk's sample grid and mesh buffers, shared by both backends."""

from ..core.settings import CHUNK_CELLS

CELLS = CHUNK_CELLS  # 16 cells per edge
SAMPLES = CELLS + 1  # 17 samples per edge carry the surface
GRID = SAMPLES + 2  # 19: one apron sample each side, for central-difference gradients at the faces
GRID_POINTS = GRID**3
EDGE_SLOTS = 3 * SAMPLES**3  # edge id = ((axis * 17 + k) * 17 + j) * 17 + i
CELL_COUNT = CELLS**3
FLOATS_PER_VERTEX = 6  # position xyz, normal xyz

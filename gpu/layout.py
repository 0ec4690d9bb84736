"""Sizes of one chunk's sample grid and mesh buffers, shared by both backends."""

from ..core.chunks import CHUNK_CELLS

CELLS = CHUNK_CELLS  # 16 cells per edge
SAMPLES = CELLS + 1  # 17 samples per edge carry the surface
GRID = SAMPLES + 2  # 19: one apron sample each side, for central-difference gradients at the faces
GRID_POINTS = GRID**3
GRID_ROWS = GRID**2  # the density pass runs one invocation per grid row along x
SAMPLE_COUNT = SAMPLES**3  # each sample owns its three forward edges and, below the far faces, a cell
APRON_POINTS = GRID_POINTS - SAMPLE_COUNT  # 1,946: computed only where normals read them (apron.comp)
ROWS = SAMPLES * SAMPLES  # the meshing passes run one invocation per row of 17 samples along x
FLOATS_PER_VERTEX = 6  # position xyz, normal xyz

"""What a uniform bake will cost, known before anything is generated or allocated."""

from __future__ import annotations

import math
import os

from ..core.settings import PlanetSettings

# Marching cubes on a smooth sphere gives about 2.3 triangles per cell of surface area; noise and caves
# add surface: 4 is a safe upper estimate for the planets the presets make.
TRIANGLES_PER_CELL_AREA = 4.0
# Bytes per triangle through the whole bake: chunk arrays, the welded copy, and Blender's mesh
# (corners, faces, vertices with normals, height and slope), with about half a vertex per triangle.
BYTES_PER_TRIANGLE = 400


def estimate_uniform_bake(planet: PlanetSettings, level: int) -> tuple[int, int]:
    """(triangles, bytes) a uniform bake of the whole planet at `level` will need, at most about."""
    cell = planet.voxel_size * (1 << level)
    mean_radius = 0.5 * (planet.inner_radius + planet.outer_radius)
    triangles = int(TRIANGLES_PER_CELL_AREA * 4 * math.pi * mean_radius**2 / cell**2)
    return triangles, triangles * BYTES_PER_TRIANGLE


def available_memory_bytes() -> int:
    """Memory the system can still hand out (MemAvailable on Linux; physical memory elsewhere)."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return 8 * 2**30

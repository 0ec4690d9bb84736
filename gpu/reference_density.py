"""Density field in numpy: the oracle for density.comp and the CPU fallback.

Every step mirrors noise.glsl operation by operation (float64 where the shader uses double, float32
elsewhere), so the two backends agree to float32 rounding.
"""

from __future__ import annotations

import numpy as np

from .noise_params import NoiseParams, pcg_hash

F3 = 1.0 / 3.0
G3 = 1.0 / 6.0
# Kernel radius^2 of 0.5 keeps each corner inside its simplex, so the noise is continuous (0.6, the
# classic choice, leaks across cells and jumps there). 76 maps the measured peak (~0.0130) to ~1.
KERNEL_R2 = 0.5
NOISE_SCALE = 76.0
LATTICE_WRAP = 16777216.0  # noise lattice period 2**24 cells: keeps hashes in int range at any scale

# The 12 edge midpoints of a cube: Perlin's gradient set.
GRADIENTS = np.array(
    [(1, 1, 0), (-1, 1, 0), (1, -1, 0), (-1, -1, 0), (1, 0, 1), (-1, 0, 1), (1, 0, -1), (-1, 0, -1),
     (0, 1, 1), (0, -1, 1), (0, 1, -1), (0, -1, -1)],
    dtype=np.float32,
)


def _corner_hash(ix, iy, iz, seed):
    mask = np.uint32(0xFFFFFF)
    with np.errstate(over="ignore"):
        h = pcg_hash((iz & mask) + seed)
        h = pcg_hash((iy & mask) + h)
        h = pcg_hash((ix & mask) + h)
    return h


def simplex3(q: np.ndarray, seed: np.uint32) -> np.ndarray:
    """3D simplex noise in [-1, 1] at float64 points q[..., 3] (Perlin 2001, Gustavson's layout)."""
    qx, qy, qz = q[..., 0], q[..., 1], q[..., 2]
    s = (qx + qy + qz) * F3
    fx, fy, fz = np.floor(qx + s), np.floor(qy + s), np.floor(qz + s)
    t = (fx + fy + fz) * G3
    x0 = (qx - (fx - t)).astype(np.float32)
    y0 = (qy - (fy - t)).astype(np.float32)
    z0 = (qz - (fz - t)).astype(np.float32)
    ix = (fx - LATTICE_WRAP * np.floor(fx / LATTICE_WRAP)).astype(np.int64).astype(np.uint32)
    iy = (fy - LATTICE_WRAP * np.floor(fy / LATTICE_WRAP)).astype(np.int64).astype(np.uint32)
    iz = (fz - LATTICE_WRAP * np.floor(fz / LATTICE_WRAP)).astype(np.int64).astype(np.uint32)

    # Simplex corner order, as Ashima's branch-free form: g = (x>=y, y>=z, z>=x), l = not g.
    gx, gy, gz = x0 >= y0, y0 >= z0, z0 >= x0
    lx, ly, lz = ~gx, ~gy, ~gz
    i1, j1, k1 = ((a & b).astype(np.uint32) for a, b in ((gx, lz), (gy, lx), (gz, ly)))
    i2, j2, k2 = ((a | b).astype(np.uint32) for a, b in ((gx, lz), (gy, lx), (gz, ly)))

    g3 = np.float32(G3)
    corners = (
        (np.uint32(0), np.uint32(0), np.uint32(0), x0, y0, z0),
        (i1, j1, k1, x0 - i1.astype(np.float32) + g3, y0 - j1.astype(np.float32) + g3,
         z0 - k1.astype(np.float32) + g3),
        (i2, j2, k2, x0 - i2.astype(np.float32) + np.float32(2 * G3),
         y0 - j2.astype(np.float32) + np.float32(2 * G3), z0 - k2.astype(np.float32) + np.float32(2 * G3)),
        (np.uint32(1), np.uint32(1), np.uint32(1), x0 - np.float32(1 - 3 * G3),
         y0 - np.float32(1 - 3 * G3), z0 - np.float32(1 - 3 * G3)),
    )
    total = np.zeros(x0.shape, dtype=np.float32)
    for ox, oy, oz, cx, cy, cz in corners:
        t = np.float32(KERNEL_R2) - (cx * cx + cy * cy + cz * cz)
        h = _corner_hash(ix + ox, iy + oy, iz + oz, seed) % np.uint32(12)
        g = GRADIENTS[h]
        t = np.maximum(t, np.float32(0))
        t2 = t * t
        total += t2 * t2 * (g[..., 0] * cx + g[..., 1] * cy + g[..., 2] * cz)
    return np.clip(np.float32(NOISE_SCALE) * total, np.float32(-1), np.float32(1))


def density(lattice: np.ndarray, p: NoiseParams) -> np.ndarray:
    """Signed density at integer lattice points (int64 [..., 3]); negative inside the planet."""
    g = lattice.astype(np.float64)
    sphere = (np.sqrt(np.sum((g * p.voxel_size) ** 2, axis=-1)) - p.radius).astype(np.float32)
    fbm = np.zeros(sphere.shape, dtype=np.float32)
    for o in range(p.octaves):
        n = simplex3(g * p.scales[o], p.seeds[o])
        fbm += p.weights[o] * (np.float32(0.5) + np.float32(0.5) * n)
    elevation = p.amplitude * np.maximum(np.float32(0), fbm - p.min_height)
    return sphere - elevation

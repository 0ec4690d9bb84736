"""Density field in numpy: the oracle for density.comp and the CPU fallback.

Every step mirrors noise.glsl operation by operation (int64 for the fixed-point product, float64 for
the sphere distance, float32 elsewhere), so the two backends agree to float32 rounding.
"""

from __future__ import annotations

import numpy as np

from .noise_params import NoiseParams, pcg_hash

F3 = np.float32(1.0 / 3.0)
G3 = np.float32(1.0 / 6.0)
# Kernel radius^2 of 0.5 keeps each corner inside its simplex, so the noise is continuous (0.6, the
# classic choice, leaks across cells and jumps there). 76 maps the measured peak (~0.0130) to ~1.
KERNEL_R2 = np.float32(0.5)
NOISE_SCALE = np.float32(76.0)
LATTICE_MASK = np.uint32(0xFFFFFF)  # noise lattice period 2**24 cells



def corner_hash(cell: np.ndarray, seed: np.uint32) -> np.ndarray:
    c = cell & LATTICE_MASK
    with np.errstate(over="ignore"):
        mixed = ((c[..., 0] * np.uint32(0x8DA6B343)) ^ (c[..., 1] * np.uint32(0xD8163841))
                 ^ (c[..., 2] * np.uint32(0xCB1AB31F)) ^ seed)
    return pcg_hash(mixed)


def gradient_dot(h: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Dot with one of Perlin's 12 cube-edge gradients, picked by the top 4 hash bits."""
    b = h >> np.uint32(28)
    u = np.where(b < 8, x[..., 0], x[..., 1])
    v = np.where(b < 4, x[..., 1], np.where((b == 12) | (b == 14), x[..., 0], x[..., 2]))
    return np.where(b & 1 == 0, u, -u) + np.where(b & 2 == 0, v, -v)


def _corner(x: np.ndarray, cell: np.ndarray, seed: np.uint32) -> np.ndarray:
    """One simplex corner's contribution; x float32 [..., 3], cell uint32 [..., 3]."""
    t = np.maximum(KERNEL_R2 - (x[..., 0] * x[..., 0] + x[..., 1] * x[..., 1] + x[..., 2] * x[..., 2]),
                   np.float32(0))
    t2 = t * t
    return t2 * t2 * gradient_dot(corner_hash(cell, seed), x)


def split_fixed(lattice: np.ndarray, p: NoiseParams, o: int) -> tuple[np.ndarray, np.ndarray]:
    """Noise-space point of lattice points for octave o, as (integer cell anchor, float32 fraction)."""
    q = lattice.astype(np.int64) * np.int64(p.scale_fixed[o])  # exact: |q| < 2**61
    shift = int(p.shift[o])
    anchor = q >> (32 + shift)
    hi = (q >> 32) & ((1 << shift) - 1)
    lo = q & 0xFFFFFFFF
    frac = hi.astype(np.float32) * p.hi_scale[o] + lo.astype(np.float32) * p.lo_scale[o]
    return anchor, frac


def simplex3(anchor: np.ndarray, f: np.ndarray, seed: np.uint32) -> np.ndarray:
    """3D simplex noise in [-1, 1] at noise-space points anchor + f (anchor int64, f float32 in [0, 1))."""
    s = anchor[..., 0] + anchor[..., 1] + anchor[..., 2]
    m = np.floor_divide(s, 3)
    r = (s - 3 * m).astype(np.float32)
    # Skew relative to the anchor: the skewed cell is anchor + m + floor(u), exactly.
    u = f + ((r + (f[..., 0] + f[..., 1] + f[..., 2])) * F3)[..., None]
    fl = np.floor(u)
    x0 = f - fl + ((r + (fl[..., 0] + fl[..., 1] + fl[..., 2])) * G3)[..., None]
    cell = (anchor + m[..., None] + fl.astype(np.int64)).astype(np.uint32)

    # Simplex corner order, as Ashima's branch-free form: g = (x>=y, y>=z, z>=x), l = not g.
    gx, gy, gz = x0[..., 0] >= x0[..., 1], x0[..., 1] >= x0[..., 2], x0[..., 2] >= x0[..., 0]
    lx, ly, lz = ~gx, ~gy, ~gz
    i1 = np.stack([gx & lz, gy & lx, gz & ly], axis=-1)
    i2 = np.stack([gx | lz, gy | lx, gz | ly], axis=-1)

    n = _corner(x0, cell, seed)
    n += _corner(x0 - i1.astype(np.float32) + G3, cell + i1.astype(np.uint32), seed)
    n += _corner(x0 - i2.astype(np.float32) + np.float32(2.0) * G3, cell + i2.astype(np.uint32), seed)
    n += _corner(x0 - (np.float32(1.0) - np.float32(3.0) * G3), cell + np.uint32(1), seed)
    return np.clip(NOISE_SCALE * n, np.float32(-1), np.float32(1))


def density(lattice: np.ndarray, p: NoiseParams) -> np.ndarray:
    """Signed density at integer lattice points (int64 [..., 3]); negative inside the planet."""
    g = lattice.astype(np.float64) * p.voxel_size
    sphere = (np.sqrt(g[..., 0] * g[..., 0] + g[..., 1] * g[..., 1] + g[..., 2] * g[..., 2])
              - p.radius).astype(np.float32)
    fbm = np.full(sphere.shape, p.fbm_base, dtype=np.float32)
    for o in range(p.octaves):
        anchor, frac = split_fixed(lattice, p, o)
        fbm += p.weights[o] * (np.float32(0.5) + np.float32(0.5) * simplex3(anchor, frac, p.seeds[o]))
    elevation = p.amplitude * np.maximum(np.float32(0), fbm - p.min_height)
    return sphere - elevation

"""Per-octave constants shared verbatim by the GPU shader and the numpy reference.

Noise space is reached from the integer lattice in fixed point: q = g * s_fixed / 2**F, an exact
64-bit integer product split into an integer cell anchor and a fraction. Every later step works on
small numbers in float32, so the noise is as precise at Earth scale as at the origin, runs at float
speed (no doubles), and stays a pure function of the lattice point: neighbouring chunks compute
bit-identical samples on their shared faces.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core.settings import MAX_OCTAVES, PlanetSettings

# Octaves with more than this many cycles per level-0 voxel only alias; they are replaced by their mean.
MAX_CYCLES_PER_VOXEL = 0.5


def pcg_hash(v: np.ndarray) -> np.ndarray:
    """PCG-RXS-M-XS 32-bit integer hash (O'Neill), identical to pcg_hash() in noise.glsl."""
    v = np.asarray(v, dtype=np.uint32)
    with np.errstate(over="ignore"):
        state = v * np.uint32(747796405) + np.uint32(2891336453)
        word = ((state >> ((state >> np.uint32(28)) + np.uint32(4))) ^ state) * np.uint32(277803737)
    return (word >> np.uint32(22)) ^ word


@dataclass(frozen=True)
class NoiseParams:
    scale_fixed: np.ndarray  # int32 [MAX_OCTAVES]: cycles per voxel * 2**F, in [2**30, 2**31)
    shift: np.ndarray  # int32: F - 32 (F >= 32, since cycles per voxel < 0.5)
    hi_scale: np.ndarray  # float32: 2**(32 - F), weight of the fraction bits above bit 32
    lo_scale: np.ndarray  # float32: 2**-F, weight of the low 32 bits
    seeds: np.ndarray  # uint32: per-octave hash seed
    weights: np.ndarray  # float32: persistence**o, normalised so the fBm spans [0, 1]
    octaves: int  # octaves evaluated (the finest, aliasing ones are folded into fbm_base)
    fbm_base: np.float32  # mean contribution of the folded octaves
    voxel_size: float
    radius: float
    amplitude: np.float32
    min_height: np.float32


def noise_params(planet: PlanetSettings) -> NoiseParams:
    n = planet.noise
    raw = np.array([n.persistence**o if o < n.octaves else 0.0 for o in range(MAX_OCTAVES)])
    weights = (raw / raw.sum()).astype(np.float32)
    scale_fixed = np.zeros(MAX_OCTAVES, np.int64)
    shift = np.zeros(MAX_OCTAVES, np.int32)
    active = 0
    for o in range(n.octaves):
        cycles = planet.voxel_size * n.frequency * n.lacunarity**o
        if cycles >= MAX_CYCLES_PER_VOXEL:
            break  # octaves only grow finer from here
        f = 32 + max(0, -math.floor(math.log2(cycles)) - 2)  # puts cycles * 2**f in [2**30, 2**31)
        f = min(f, 63)
        fixed = round(cycles * 2.0**f)
        while fixed >= 2**31:  # guard against rounding up at the top of the range
            f -= 1
            fixed = round(cycles * 2.0**f)
        scale_fixed[o], shift[o] = fixed, f - 32
        active = o + 1
    with np.errstate(over="ignore"):
        base = np.uint32(n.seed & 0xFFFFFFFF)
        seeds = pcg_hash(base + np.arange(MAX_OCTAVES, dtype=np.uint32) * np.uint32(0x9E3779B9))
    fbm_base = np.float32(0)
    for o in range(active, n.octaves):
        fbm_base += np.float32(0.5) * weights[o]
    return NoiseParams(
        scale_fixed=scale_fixed.astype(np.int32),
        shift=shift,
        hi_scale=np.array([2.0 ** (-s) for s in shift], dtype=np.float32),
        lo_scale=np.array([2.0 ** (-(s + 32)) for s in shift], dtype=np.float32),
        seeds=seeds.astype(np.uint32),
        weights=weights,
        octaves=active,
        fbm_base=fbm_base,
        voxel_size=float(planet.voxel_size),
        radius=float(planet.radius),
        amplitude=np.float32(n.amplitude),
        min_height=np.float32(n.min_height),
    )

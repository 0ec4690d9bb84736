"""Per-octave constants shared verbatim by the GPU shader and the numpy reference.

They are computed once on the CPU in float64 and handed to both backends, so the two evaluate the very
same numbers and their densities agree to float32 rounding.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.settings import MAX_OCTAVES, PlanetSettings


def pcg_hash(v: np.ndarray) -> np.ndarray:
    """PCG-RXS-M-XS 32-bit integer hash (O'Neill), identical to pcg_hash() in noise.glsl."""
    v = np.asarray(v, dtype=np.uint32)
    with np.errstate(over="ignore"):
        state = v * np.uint32(747796405) + np.uint32(2891336453)
        word = ((state >> ((state >> np.uint32(28)) + np.uint32(4))) ^ state) * np.uint32(277803737)
    return (word >> np.uint32(22)) ^ word


@dataclass(frozen=True)
class NoiseParams:
    scales: np.ndarray  # float64 [MAX_OCTAVES]: lattice voxel -> noise space, per octave
    seeds: np.ndarray  # uint32 [MAX_OCTAVES]: per-octave hash seed
    weights: np.ndarray  # float32 [MAX_OCTAVES]: persistence^o, normalised so the fBm spans [0, 1]
    octaves: int
    voxel_size: float
    radius: float
    amplitude: np.float32
    min_height: np.float32


def noise_params(planet: PlanetSettings) -> NoiseParams:
    n = planet.noise
    o = np.arange(MAX_OCTAVES)
    scales = np.where(o < n.octaves, planet.voxel_size * n.frequency * n.lacunarity ** o, 0.0)
    raw = np.where(o < n.octaves, n.persistence ** o, 0.0)
    weights = (raw / raw.sum()).astype(np.float32)
    with np.errstate(over="ignore"):
        base = np.uint32(n.seed & 0xFFFFFFFF)
        seeds = pcg_hash(base + o.astype(np.uint32) * np.uint32(0x9E3779B9))
    return NoiseParams(
        scales=scales.astype(np.float64),
        seeds=seeds.astype(np.uint32),
        weights=weights,
        octaves=n.octaves,
        voxel_size=float(planet.voxel_size),
        radius=float(planet.radius),
        amplitude=np.float32(n.amplitude),
        min_height=np.float32(n.min_height),
    )

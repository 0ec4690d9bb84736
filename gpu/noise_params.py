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
from functools import lru_cache

import numpy as np

from ..core.settings import (
    CRATER_FIELDS,
    CRATER_FINE,
    CRATER_MARGIN,
    CRATER_RADIUS,
    CRATER_REACH,
    CRATER_SELECT,
    MAX_OCTAVES,
    PlanetSettings,
)

# Octaves with more than this many cycles per level-0 voxel only alias; they are replaced by their mean.
MAX_CYCLES_PER_VOXEL = 0.5
# A sample farther than this many of its chunk's sample steps outside the shell that holds all surface
# (inner_radius..outer_radius) skips the noise: no vertex reads its value. A vertex lies on a crossed
# edge (up to 2 steps long: transition cells' coarse edges) whose zero is inside the shell, and its
# normal reads one step further (central differences), so 3 steps would do; 4 leaves room for rounding.
# Such a sample gets its distance to the shell instead, which has the sign of the true density.
SHELL_SKIP_STEPS = 4
# Noise channels: the 16 octaves, then one each for the continent mask, the warp field and the caves,
# then the crater fields' cells (largest first).
CONTINENT, WARP, CAVE = MAX_OCTAVES, MAX_OCTAVES + 1, MAX_OCTAVES + 2
CRATER = MAX_OCTAVES + 3  # CRATER + k: crater field k
CHANNELS = CRATER + CRATER_FIELDS
# Seeds: one per octave, then continent, three warp axes, two cave fields, the crater fields.
SEED_CONTINENT, SEED_WARP, SEED_CAVE, SEED_CRATER = MAX_OCTAVES, MAX_OCTAVES + 1, MAX_OCTAVES + 4, MAX_OCTAVES + 6
SEEDS = SEED_CRATER + CRATER_FIELDS
# Layer flags (bit mask shared with params.glsl).
FLAG_CONTINENTS, FLAG_RIDGES, FLAG_WARP, FLAG_TERRACES, FLAG_CAVES = 1, 2, 4, 8, 16
FLAG_EROSION, FLAG_CRATERS = 32, 64
# Craters: the smallest radius as a share of the largest, and the flat floor's radius as a share of the
# crater's.
# Erosion: the land height (as a share of the land's range) from which the finer octaves keep their full
# detail. fBm seldom nears its top, so the peaks sit at about half the range.
EROSION_SPAN = 0.5
CRATER_SMALLEST = 0.4
CRATER_FLOOR = 0.35


def _crater_cells(planet: PlanetSettings, k: int) -> float:
    """Cells per Blender unit of crater field k."""
    return planet.layers.crater_frequency * CRATER_FINE**k


# The terrain layers' constants (NoiseParams.layer, float32 on both backends), in block order, each
# with how it derives from the settings.
LAYER_CONSTANTS = {
    "continent_threshold": lambda planet: planet.layers.continent_threshold,
    "ocean_depth": lambda planet: planet.layers.ocean_depth,
    "ridge_height": lambda planet: planet.layers.ridge_height,
    "warp_voxels": lambda planet: planet.layers.warp_amplitude / planet.voxel_size,  # the warp is in voxels
    "terrace_step": lambda planet: planet.layers.terrace_step,
    "terrace_sharpness": lambda planet: planet.layers.terrace_sharpness,
    "cave_thickness": lambda planet: planet.layers.cave_thickness,
    # Blender units per unit of cave noise (roughly a distance)
    "cave_reach": lambda planet: 0.5 / planet.layers.cave_frequency,
    "cave_depth_min": lambda planet: planet.layers.cave_depth_min,
    "cave_depth_max": lambda planet: planet.layers.cave_depth_max,
    "erosion_strength": lambda planet: planet.layers.erosion_strength,
    "erosion_valleys": lambda planet: planet.layers.erosion_valleys,
    "erosion_plains": lambda planet: planet.layers.erosion_plains * planet.noise.elevation_bound,  # in units
    "erosion_peaks": lambda planet: planet.layers.erosion_peaks,
    # 1 / the highest the base fBm reaches (the peaks' remap works on the height as a share of it)
    "erosion_peaks_scale": lambda planet: 1.0 / max(planet.noise.elevation_bound, 1e-30),
    "crater_rim": lambda planet: planet.layers.crater_rim,
    "crater_radius": lambda planet: CRATER_RADIUS,  # the largest radius, in cells
    "crater_smallest": lambda planet: CRATER_SMALLEST,
    "crater_floor2": lambda planet: CRATER_FLOOR**2,  # profiles work on x^2 (no square root)
    "crater_bowl": lambda planet: 1.0 / (1.0 - CRATER_FLOOR**2),
    "crater_reach2": lambda planet: CRATER_REACH**2,
    "crater_reach_scale": lambda planet: 1.0 / (CRATER_REACH**2 - 1.0),  # the rim's fall-off, as a product
    # A crater whose centre lies this many cells or less above or below the ground is cut whole, one this
    # many or more not at all.
    "crater_select_full": lambda planet: CRATER_SELECT[0],
    "crater_select_none": lambda planet: CRATER_SELECT[1],
    "crater_select_scale": lambda planet: 1.0 / (CRATER_SELECT[1] - CRATER_SELECT[0]),
}
# Per crater field k (largest first), arrays of CRATER_FIELDS floats on both backends: bowl depth in
# Blender units per cell of crater radius, cells per unit, and the height above or below the ground from
# which the field fades out (its deepest bowl; rims are never higher), over CRATER_MARGIN cells.
CRATER_FIELD_CONSTANTS = {
    "crater_unit": lambda planet, k: planet.layers.crater_depth / _crater_cells(planet, k),
    "crater_cells": _crater_cells,
    "crater_band": lambda planet, k: planet.layers.crater_depth * CRATER_RADIUS / _crater_cells(planet, k),
    "crater_band_scale": lambda planet, k: _crater_cells(planet, k) / CRATER_MARGIN,  # 1 / the fade's width
}
DOUBLE_FIELDS = ("voxel_size", "radius", "inner_radius", "outer_radius")


def split_double(value: float) -> np.ndarray:
    """float32 [hi, lo] with hi + lo = value to about 48 bits (float_float.glsl's representation)."""
    hi = np.float32(value)
    return np.array([hi, np.float32(value - float(hi))], dtype=np.float32)


# The Params uniform block, field by field: (GLSL type, name, array length or None). Both the std140
# packer (block_packing.pack_params) and the block params.glsl declares (params_block_glsl) come from this
# table, so a field added here reaches both in step. Names are NoiseParams attributes or layer keys.
PARAMS_BLOCK = (
    ("double", "voxel_size", None),
    ("double", "radius", None),
    ("double", "inner_radius", None),  # the shell that holds all surface (SHELL_SKIP_STEPS)
    ("double", "outer_radius", None),
    # The same four as float-float pairs (hi, lo: about 48 bits), for GPUs without doubles (NO_F64).
    *(("float", f"{name}_split", 2) for name in DOUBLE_FIELDS),
    ("uint", "zero", None),
    ("int", "scale_fixed", CHANNELS),
    ("int", "shift", CHANNELS),
    ("float", "hi_scale", CHANNELS),
    ("float", "lo_scale", CHANNELS),
    ("float", "cycles", CHANNELS),
    ("uint", "seeds", SEEDS),  # octaves, continent, warp x/y/z, cave a/b
    ("float", "weights", MAX_OCTAVES),
    ("float", "erosion_slope", MAX_OCTAVES),  # erosion: octave noise gradient to elevation slope
    ("float", "erosion_scale", MAX_OCTAVES),  # erosion: fbm so far to normalised land height, scale...
    ("float", "erosion_offset", MAX_OCTAVES),  # ...and offset
    ("float", "fbm_base", None),
    ("float", "amplitude", None),
    ("float", "min_height", None),
    ("int", "octaves", None),
    ("int", "flags", None),  # the layer bit mask; the density shader is compiled per mask (LAYER_FLAGS)
    *(("float", name, CRATER_FIELDS) for name in CRATER_FIELD_CONSTANTS),
    *(("float", name, None) for name in LAYER_CONSTANTS),
)


def params_block_glsl() -> str:
    """The members of params.glsl's Params block, one per line, from PARAMS_BLOCK. Where the GPU has no
    doubles (NO_F64) a double's 8 bytes are a uvec2 no code reads, so the std140 layout stays the same."""
    def member(kind: str, name: str, length: int | None) -> str:
        if kind == "double":
            return f"#ifdef NO_F64\n    uvec2 {name}_bits;\n#else\n    double {name};\n#endif"
        return f"    {kind} {name}[{length}];" if length else f"    {kind} {name};"

    return "\n".join(member(*field) for field in PARAMS_BLOCK)


def pcg_hash(v: np.ndarray) -> np.ndarray:
    """PCG-RXS-M-XS 32-bit integer hash (O'Neill), identical to pcg_hash() in noise.glsl."""
    v = np.asarray(v, dtype=np.uint32)
    with np.errstate(over="ignore"):
        state = v * np.uint32(747796405) + np.uint32(2891336453)
        word = ((state >> ((state >> np.uint32(28)) + np.uint32(4))) ^ state) * np.uint32(277803737)
    return (word >> np.uint32(22)) ^ word


@dataclass(frozen=True)
class NoiseParams:
    scale_fixed: np.ndarray  # int32 [CHANNELS]: cycles per voxel * 2**F, in [2**30, 2**31)
    shift: np.ndarray  # int32: F - 32 (F >= 32, since cycles per voxel < 0.5)
    hi_scale: np.ndarray  # float32: 2**(32 - F), weight of the fraction bits above bit 32
    lo_scale: np.ndarray  # float32: 2**-F, weight of the low 32 bits
    cycles: np.ndarray  # float32: cycles per voxel (scales the warp offset, in voxels)
    seeds: np.ndarray  # uint32 [SEEDS]
    weights: np.ndarray  # float32 [MAX_OCTAVES]: persistence**o, normalised so the fBm spans [0, 1]
    # float32 [MAX_OCTAVES], erosion only: slope (elevation per unit) per unit of noise gradient in noise
    # space, and fbm * scale + offset = the land height (0 at min_height, 1 at the top) of the octaves so far.
    erosion_slope: np.ndarray
    erosion_scale: np.ndarray
    erosion_offset: np.ndarray
    octaves: int  # octaves evaluated (the finest, aliasing ones are folded into fbm_base)
    fbm_base: np.float32  # mean contribution of the folded octaves
    voxel_size: float
    radius: float
    inner_radius: float  # no surface nearer the centre (PlanetSettings.inner_radius): solid below
    outer_radius: float  # no surface farther out: air above
    amplitude: np.float32
    min_height: np.float32
    flags: int
    layer: dict  # float32 layer constants by name (see params.glsl); the crater fields' are arrays
    zero: int = 0  # read at run time by hold() (params.glsl), so a compiler cannot fold what it hides

    def __getattr__(self, name: str):  # voxel_size_split etc.: the Params block's float-float copies
        if name.endswith("_split") and name[: -len("_split")] in DOUBLE_FIELDS:
            return split_double(getattr(self, name[: -len("_split")]))
        raise AttributeError(name)


def _fixed(cycles: float) -> tuple[int, int]:
    """(scale_fixed, F - 32) with cycles * 2**F in [2**30, 2**31)."""
    f = 32 + max(0, -math.floor(math.log2(cycles)) - 2)
    f = min(f, 63)
    fixed = round(cycles * 2.0**f)
    while fixed >= 2**31:  # guard against rounding up at the top of the range
        f -= 1
        fixed = round(cycles * 2.0**f)
    return fixed, f - 32


@lru_cache(maxsize=16)  # settings are frozen and hashable; every batch asks, and deriving costs far more than a lookup
def noise_params(planet: PlanetSettings) -> NoiseParams:
    """The shared constants of a planet's density (cached: treat the arrays as read-only). They do not
    depend on the edits, which the density pass gets per chunk (core/edits.py)."""
    if len(planet.edits):
        return noise_params(planet.base)
    n, layers = planet.noise, planet.layers
    raw = np.array([n.persistence**o if o < n.octaves else 0.0 for o in range(MAX_OCTAVES)])
    weights = (raw / raw.sum()).astype(np.float32)
    cycles = np.zeros(CHANNELS, np.float64)
    active = 0
    for o in range(n.octaves):
        c = planet.voxel_size * n.frequency * n.lacunarity**o
        if c >= MAX_CYCLES_PER_VOXEL:
            break  # octaves only grow finer from here
        cycles[o] = c
        active = o + 1
    # Channels of disabled layers stay 0 (unused; settings validation only checks enabled ones).
    cycles[CONTINENT] = planet.voxel_size * layers.continent_frequency if layers.continents else 0.0
    cycles[WARP] = planet.voxel_size * layers.warp_frequency if layers.warp else 0.0
    cycles[CAVE] = planet.voxel_size * layers.cave_frequency if layers.caves else 0.0
    for k in range(CRATER_FIELDS):
        cycles[CRATER + k] = planet.voxel_size * _crater_cells(planet, k) if layers.craters else 0.0
    scale_fixed = np.zeros(CHANNELS, np.int64)
    shift = np.zeros(CHANNELS, np.int32)
    for ch in range(CHANNELS):
        if cycles[ch] > 0:
            scale_fixed[ch], shift[ch] = _fixed(float(cycles[ch]))
    with np.errstate(over="ignore"):
        base = np.arange(SEEDS, dtype=np.uint32) * np.uint32(0x9E3779B9)
        seeds = pcg_hash(np.uint32(n.seed & 0xFFFFFFFF) + base)
        seeds[SEED_CONTINENT] = pcg_hash(np.uint32(layers.continent_seed & 0xFFFFFFFF) + base[SEED_CONTINENT])
        for i in range(3):
            seeds[SEED_WARP + i] = pcg_hash(np.uint32(layers.warp_seed & 0xFFFFFFFF) + base[SEED_WARP + i])
        for i in range(2):
            seeds[SEED_CAVE + i] = pcg_hash(np.uint32(layers.cave_seed & 0xFFFFFFFF) + base[SEED_CAVE + i])
        for i in range(CRATER_FIELDS):
            seeds[SEED_CRATER + i] = pcg_hash(np.uint32(layers.crater_seed & 0xFFFFFFFF) + base[SEED_CRATER + i])
    fbm_base = np.float32(0)
    for o in range(active, n.octaves):
        fbm_base += np.float32(0.5) * weights[o]
    # Erosion: d(elevation)/d(world) of octave o is amplitude * weight * 0.5 * dn/dq * cycles / voxel_size.
    slope = np.zeros(MAX_OCTAVES)
    scale, offset = np.zeros(MAX_OCTAVES), np.ones(MAX_OCTAVES)  # octave 0: nothing below it yet, no fade
    slope[:active] = [n.amplitude * float(weights[o]) * 0.5 * cycles[o] / planet.voxel_size for o in range(active)]
    for o in range(1, active):
        so_far = float(weights[:o].astype(np.float64).sum())  # the octaves so far span [0, so_far]
        scale[o] = 1.0 / (so_far * (1.0 - n.min_height) * EROSION_SPAN)
        offset[o] = -(float(fbm_base) + n.min_height * so_far) * scale[o]
    flags = ((FLAG_CONTINENTS if layers.continents else 0) | (FLAG_RIDGES if layers.ridges else 0)
             | (FLAG_WARP if layers.warp else 0) | (FLAG_TERRACES if layers.terraces else 0)
             | (FLAG_CAVES if layers.caves else 0) | (FLAG_EROSION if layers.erosion else 0)
             | (FLAG_CRATERS if layers.craters else 0))
    layer = {name: np.float32(value(planet)) for name, value in LAYER_CONSTANTS.items()}
    for name, value in CRATER_FIELD_CONSTANTS.items():
        layer[name] = np.array([value(planet, k) for k in range(CRATER_FIELDS)], dtype=np.float32)
        layer[name].flags.writeable = False
    params = NoiseParams(
        scale_fixed=scale_fixed.astype(np.int32),
        shift=shift,
        hi_scale=np.array([2.0 ** (-s) for s in shift], dtype=np.float32),
        lo_scale=np.array([2.0 ** (-(s + 32)) for s in shift], dtype=np.float32),
        cycles=cycles.astype(np.float32),
        seeds=seeds.astype(np.uint32),
        weights=weights,
        erosion_slope=slope.astype(np.float32),
        erosion_scale=scale.astype(np.float32),
        erosion_offset=offset.astype(np.float32),
        octaves=active,
        fbm_base=fbm_base,
        voxel_size=float(planet.voxel_size),
        radius=float(planet.radius),
        inner_radius=float(planet.inner_radius),
        outer_radius=float(planet.outer_radius),
        amplitude=np.float32(n.amplitude),
        min_height=np.float32(n.min_height),
        flags=flags,
        layer=layer,
    )
    for value in vars(params).values():  # shared by every caller (the cache): read-only
        if isinstance(value, np.ndarray):
            value.flags.writeable = False
    return params



"""Density field in numpy: the oracle for density.comp and the CPU fallback.

Every step mirrors noise.glsl operation by operation (int64 for the fixed-point product, float64 for
the sphere distance, float32 elsewhere), so the two backends agree to float32 rounding.
"""

from __future__ import annotations

import numpy as np

from .noise_params import (
    CAVE,
    CONTINENT,
    CRATER,
    CRATER_FIELDS,
    FLAG_CAVES,
    FLAG_CONTINENTS,
    FLAG_CRATERS,
    FLAG_EROSION,
    FLAG_RIDGES,
    FLAG_TERRACES,
    FLAG_WARP,
    SEED_CAVE,
    SEED_CONTINENT,
    SEED_CRATER,
    SEED_WARP,
    WARP,
    NoiseParams,
    pcg_hash,
)

F3 = np.float32(1.0 / 3.0)
G3 = np.float32(1.0 / 6.0)
# Kernel radius^2 of 0.5 keeps each corner inside its simplex, so the noise is continuous (0.6, the
# classic choice, leaks across cells and jumps there). 76 maps the kernel sum's peak (about 0.0130) to about 1.
KERNEL_R2 = np.float32(0.5)
NOISE_SCALE = np.float32(76.0)
LATTICE_MASK = np.uint32(0xFFFFFF)  # noise lattice period 2**24 cells


def split_fixed(lattice: np.ndarray, p: NoiseParams, o: int) -> tuple[np.ndarray, np.ndarray]:
    """Noise-space point of lattice points for channel o, as (integer cell anchor, float32 fraction)."""
    q = lattice.astype(np.int64) * np.int64(p.scale_fixed[o])  # exact: |q| < 2**61
    shift = int(p.shift[o])
    anchor = q >> (32 + shift)
    hi = (q >> 32) & ((1 << shift) - 1)
    lo = q & 0xFFFFFFFF
    frac = hi.astype(np.float32) * p.hi_scale[o] + lo.astype(np.float32) * p.lo_scale[o]
    return anchor, frac


def _cell_hash(cx: np.ndarray, cy: np.ndarray, cz: np.ndarray, seed: np.uint32) -> np.ndarray:
    with np.errstate(over="ignore"):
        mixed = (((cx & LATTICE_MASK) * np.uint32(0x8DA6B343)) ^ ((cy & LATTICE_MASK) * np.uint32(0xD8163841))
                 ^ ((cz & LATTICE_MASK) * np.uint32(0xCB1AB31F)) ^ seed)
    return pcg_hash(mixed)


def corner_hash(cell: np.ndarray, seed: np.uint32) -> np.ndarray:
    """The hash of lattice cells (uint32 [..., 3])."""
    return _cell_hash(cell[..., 0], cell[..., 1], cell[..., 2], seed)


# The noise below works on one array per coordinate: numpy reads a strided component of an (..., 3)
# array a cache line at a time, so every operation on one moved three times the memory (and the CPU
# fallback's threads share the memory bus).

def _gradient_dot(h: np.ndarray, x, y, z) -> np.ndarray:
    """Dot with one of Perlin's 12 cube-edge gradients, picked by the top 4 hash bits."""
    b = h >> np.uint32(28)
    u = np.where(b < 8, x, y)
    v = np.where(b < 4, y, np.where((b == 12) | (b == 14), x, z))
    return np.where(b & 1 == 0, u, -u) + np.where(b & 2 == 0, v, -v)


def _gradient_vector(h: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The components of the gradient _gradient_dot() dots with (float32, each 0 or +-1 or +-2)."""
    b = h >> np.uint32(28)
    su = np.where(b & 1 == 0, np.float32(1), np.float32(-1))
    sv = np.where(b & 2 == 0, np.float32(1), np.float32(-1))
    zero = np.float32(0)
    u_x, v_x = b < 8, (b >= 4) & ((b == 12) | (b == 14))
    v_y, v_z = b < 4, (b >= 4) & (b != 12) & (b != 14)
    return (np.where(u_x, su, zero) + np.where(v_x, sv, zero), np.where(u_x, zero, su) + np.where(v_y, sv, zero),
            np.where(v_z, sv, zero))


def _simplex_corners(anchor: np.ndarray, f: np.ndarray):
    """The four simplex corners of noise-space points anchor + f: per corner (x, y, z offsets from it,
    float32; its lattice cell, uint32 per axis)."""
    a0, a1, a2 = (np.ascontiguousarray(anchor[..., i]) for i in range(3))
    f0, f1, f2 = (np.ascontiguousarray(f[..., i]) for i in range(3))
    s = a0 + a1 + a2
    m = np.floor_divide(s, 3)
    r = (s - 3 * m).astype(np.float32)
    # Skew relative to the anchor: the skewed cell is anchor + m + floor(u), exactly.
    k = (r + (f0 + f1 + f2)) * F3
    fl = [np.floor(f0 + k), np.floor(f1 + k), np.floor(f2 + k)]
    k = (r + (fl[0] + fl[1] + fl[2])) * G3
    x0 = [f0 - fl[0] + k, f1 - fl[1] + k, f2 - fl[2] + k]
    cell = [(a + m + c.astype(np.int64)).astype(np.uint32) for a, c in zip((a0, a1, a2), fl)]
    # Simplex corner order in Ashima's branch-free form, g = (x>=y, y>=z, z>x), l = not g. The one strict
    # comparison breaks ties: with x>=y, y>=z, z>=x a point with x = y = z (every lattice point, here)
    # gets a degenerate simplex and the noise jumps there.
    gx, gy, gz = x0[0] >= x0[1], x0[1] >= x0[2], x0[2] > x0[0]
    lx, ly, lz = ~gx, ~gy, ~gz
    i1 = (gx & lz, gy & lx, gz & ly)
    i2 = (gx | lz, gy | lx, gz | ly)
    last = np.float32(1.0) - np.float32(3.0) * G3
    return [
        (x0, cell),
        ([x - i.astype(np.float32) + G3 for x, i in zip(x0, i1)], [c + i.astype(np.uint32) for c, i in zip(cell, i1)]),
        ([x - i.astype(np.float32) + np.float32(2.0) * G3 for x, i in zip(x0, i2)],
         [c + i.astype(np.uint32) for c, i in zip(cell, i2)]),
        ([x - last for x in x0], [c + np.uint32(1) for c in cell]),
    ]


def _falloff(x, y, z) -> np.ndarray:
    return np.maximum(KERNEL_R2 - (x * x + y * y + z * z), np.float32(0))


def simplex3(anchor: np.ndarray, f: np.ndarray, seed: np.uint32) -> np.ndarray:
    """3D simplex noise in [-1, 1] at noise-space points anchor + f (anchor int64, f float32 in [0, 1))."""
    n = None
    for (x, y, z), cell in _simplex_corners(anchor, f):
        t = _falloff(x, y, z)
        t2 = t * t
        term = t2 * t2 * _gradient_dot(_cell_hash(*cell, seed), x, y, z)
        n = term if n is None else n + term
    return np.clip(NOISE_SCALE * n, np.float32(-1), np.float32(1))


def simplex3_grad(anchor: np.ndarray, f: np.ndarray, seed: np.uint32) -> tuple[np.ndarray, np.ndarray]:
    """simplex3() (the same values, bit for bit) and its analytic noise-space gradient (unclamped):
    per corner dv/dx = t^4 g - 8 t^3 (g.x) x."""
    n = None
    d = [np.zeros(f.shape[:-1], dtype=np.float32) for _ in range(3)]
    for xs, cell in _simplex_corners(anchor, f):
        t = _falloff(*xs)
        t2 = t * t
        h = _cell_hash(*cell, seed)
        gx = _gradient_dot(h, *xs)
        t4, slope = t2 * t2, (np.float32(8) * t2 * t) * gx
        for axis, g in enumerate(_gradient_vector(h)):
            d[axis] += t4 * g - slope * xs[axis]
        term = t4 * gx
        n = term if n is None else n + term
    return np.clip(NOISE_SCALE * n, np.float32(-1), np.float32(1)), NOISE_SCALE * np.stack(d, axis=-1)


def smoothstep(e0, e1, x):
    """GLSL's smoothstep, written out so both backends round alike."""
    t = np.clip((x - np.float32(e0)) / np.float32(e1 - e0), np.float32(0), np.float32(1))
    return t * t * (np.float32(3) - np.float32(2) * t)


def noise_at(lattice, p: NoiseParams, channel: int, seed, warp=None) -> np.ndarray:
    """Simplex noise of a channel at lattice points, optionally displaced by `warp` (float32 voxels)."""
    anchor, frac = split_fixed(lattice, p, channel)
    if warp is not None:
        frac = frac + warp * p.cycles[channel]
        whole = np.floor(frac)
        anchor = anchor + whole.astype(np.int64)
        frac = frac - whole
    return simplex3(anchor, frac, seed)


def noise_grad_at(lattice, p: NoiseParams, channel: int, seed, warp=None) -> tuple[np.ndarray, np.ndarray]:
    """noise_at() and its noise-space gradient (the warp's own derivative left out)."""
    anchor, frac = split_fixed(lattice, p, channel)
    if warp is not None:
        frac = frac + warp * p.cycles[channel]
        whole = np.floor(frac)
        anchor = anchor + whole.astype(np.int64)
        frac = frac - whole
    return simplex3_grad(anchor, frac, seed)


def _scaled_step(e0, scale, x):
    """smoothstep(e0, e0 + 1 / scale, x) with the reciprocal of the range given (a product, not a quotient)."""
    t = np.clip((x - e0) * scale, np.float32(0), np.float32(1))
    return t * t * (np.float32(3) - np.float32(2) * t)


_CUBE = np.array([[i & 1, i >> 1 & 1, i >> 2 & 1] for i in range(8)], dtype=np.int64)


def crater_field(lattice, up, above, p: NoiseParams, k: int) -> np.ndarray:
    """Elevation of crater field k at lattice points whose height above the ground so far is `above`
    (float32 units): the craters of the 2x2x2 cells nearest each point, deepest bowl and highest rim (see
    noise.glsl)."""
    layer = p.layer
    out = np.zeros(above.shape, dtype=np.float32)
    # The field fades out above and below the ground; where it is 0 the shader skips the cells.
    faded = _scaled_step(layer["crater_band"][k], layer["crater_band_scale"][k], np.abs(above))
    near = np.nonzero(faded < np.float32(1))
    if not near[0].size:
        return out
    cell, f = split_fixed(lattice[near], p, CRATER + k)
    up, above, faded = up[near], above[near], faded[near]
    seed = p.seeds[SEED_CRATER + k]
    # The nearer neighbour along each axis: every crater that reaches the point lies in these 8 cells.
    first = np.where(f >= np.float32(0.5), 0, -1).astype(np.int64)
    height = above * layer["crater_cells"][k]  # the point's height above the ground, in cells
    unit, small, rim_height = layer["crater_unit"][k], layer["crater_smallest"], layer["crater_rim"]
    low = np.zeros(above.shape, dtype=np.float32)
    high = np.zeros(above.shape, dtype=np.float32)
    for corner in _CUBE:
        rel = first + corner
        h = corner_hash((cell + rel).astype(np.uint32), seed)
        bits = np.stack([h, h >> np.uint32(8), h >> np.uint32(16)], axis=-1) & np.uint32(255)
        centre = rel.astype(np.float32) + (np.float32(0.25) + np.float32(0.5)
                                           * (bits.astype(np.float32) * np.float32(1.0 / 256.0)))
        size = (h >> np.uint32(24)).astype(np.float32) * np.float32(1.0 / 256.0)
        radius = layer["crater_radius"] * (small + (np.float32(1) - small) * (size * size))
        o = f - centre
        a = o[..., 0] * up[..., 0] + o[..., 1] * up[..., 1] + o[..., 2] * up[..., 2]
        across = np.maximum(o[..., 0] * o[..., 0] + o[..., 1] * o[..., 1] + o[..., 2] * o[..., 2] - a * a,
                            np.float32(0))
        r2 = radius * radius
        centre_height = np.abs(height - a)
        # Where neither the profile nor the cut reaches, the shader skips the rest (the crater adds 0).
        reaches = (centre_height < layer["crater_select_none"]) & (across < layer["crater_reach2"] * r2)
        s = across / r2
        bowl = ((np.maximum(s, layer["crater_floor2"]) - np.float32(1)) * layer["crater_bowl"]
                * (np.float32(1) + rim_height) + rim_height)
        rim = rim_height * (np.float32(1) - _scaled_step(np.float32(1), layer["crater_reach_scale"], s))
        cut = np.float32(1) - _scaled_step(layer["crater_select_full"], layer["crater_select_scale"], centre_height)
        e = np.where(reaches, ((unit * radius) * np.where(s < 1, bowl, rim)) * cut, np.float32(0))
        low = np.minimum(low, e)
        high = np.maximum(high, e)
    out[near] = (low + high) * (np.float32(1) - faded)
    return out


def terrain_elevation(lattice: np.ndarray, up: np.ndarray | None, p: NoiseParams) -> np.ndarray:
    """The terrain's elevation before the continents: the warp, the octaves, erosion's peaks, the ridges."""
    layer = p.layer
    warp = None
    if p.flags & FLAG_WARP:
        warp = np.stack([noise_at(lattice, p, WARP, p.seeds[SEED_WARP + i]) for i in range(3)], axis=-1)
        warp = warp * layer["warp_voxels"]
    fbm = np.full(lattice.shape[:-1], p.fbm_base, dtype=np.float32)
    ridge = np.zeros(lattice.shape[:-1], dtype=np.float32)
    if p.flags & FLAG_EROSION:
        # Derivative-damped fBm (Quilez): each octave's deviation shrinks where the terrain so far is steep
        # (its slope, the undamped gradient of the elevation across the ground) and where it is low.
        slope = np.zeros(lattice.shape, dtype=np.float32)
        strength, valleys = layer["erosion_strength"], layer["erosion_valleys"]
    for o in range(p.octaves):
        if p.flags & FLAG_EROSION:
            n, dn = noise_grad_at(lattice, p, o, p.seeds[o], warp)
            along = slope[..., 0] * up[..., 0] + slope[..., 1] * up[..., 1] + slope[..., 2] * up[..., 2]
            steep = np.maximum(slope[..., 0] * slope[..., 0] + slope[..., 1] * slope[..., 1]
                               + slope[..., 2] * slope[..., 2] - along * along, np.float32(0))
            high = np.clip(fbm * p.erosion_scale[o] + p.erosion_offset[o], np.float32(0), np.float32(1))
            keep = (np.float32(1) - valleys * (np.float32(1) - high)) / (np.float32(1) + strength * steep)
            fbm += p.weights[o] * (np.float32(0.5) + np.float32(0.5) * (n * keep))
            slope += p.erosion_slope[o] * dn
            r = np.float32(1) - np.abs(n)
            ridge += p.weights[o] * (r * r) * keep
            continue
        n = noise_at(lattice, p, o, p.seeds[o], warp)
        fbm += p.weights[o] * (np.float32(0.5) + np.float32(0.5) * n)
        r = np.float32(1) - np.abs(n)
        ridge += p.weights[o] * (r * r)
    elevation = p.amplitude * np.maximum(np.float32(0), fbm - p.min_height)
    if p.flags & FLAG_EROSION:
        # Peaks sharp, valleys wide: the height above the plains, as a share of the most it can be, is
        # blended toward its square (slopes shrink low down and grow high up; never above the bound).
        x = elevation * layer["erosion_peaks_scale"]
        elevation = elevation + layer["erosion_peaks"] * (elevation * x - elevation)
    if p.flags & FLAG_RIDGES:
        elevation = elevation + layer["ridge_height"] * ridge
    return elevation


def density(lattice: np.ndarray, p: NoiseParams) -> np.ndarray:
    """Signed density at integer lattice points (int64 [..., 3]); negative inside the planet."""
    g = lattice.astype(np.float64) * p.voxel_size
    sphere = (np.sqrt(g[..., 0] * g[..., 0] + g[..., 1] * g[..., 1] + g[..., 2] * g[..., 2])
              - p.radius).astype(np.float32)
    layer = p.layer
    up = None
    if p.flags & (FLAG_EROSION | FLAG_CRATERS):
        r64 = np.maximum(np.sqrt(g[..., 0] * g[..., 0] + g[..., 1] * g[..., 1] + g[..., 2] * g[..., 2]), 1e-30)
        up = (g / r64[..., None]).astype(np.float32)
    if p.flags & FLAG_CONTINENTS:
        c = noise_at(lattice, p, CONTINENT, p.seeds[SEED_CONTINENT])
        th = layer["continent_threshold"]
        land = smoothstep(th - np.float32(0.15), th + np.float32(0.15), c)
        # Where the sea floor is whole (land 0) the terrain is multiplied away: only land samples get it,
        # as in noise.glsl, with the same result to the bit (0 times any finite elevation).
        elevation = np.zeros(sphere.shape, dtype=np.float32)
        on = land > 0
        elevation[on] = terrain_elevation(lattice[on], None if up is None else up[on], p)
        elevation = land * elevation - (np.float32(1) - land) * layer["ocean_depth"]
    else:
        elevation = terrain_elevation(lattice, up, p)
    if p.flags & FLAG_EROSION:
        # Sediment: land below the plains' height flattens toward the shore, by a cubic that meets the
        # terrain above it in height and slope and never raises it (so the band bounds still hold).
        plains, e = layer["erosion_plains"], elevation
        with np.errstate(divide="ignore", invalid="ignore"):
            flat = e * e * (np.float32(2) * plains - e) / (plains * plains)
        elevation = np.where((e > 0) & (e < plains), flat, e)
    if p.flags & FLAG_CRATERS:
        # After the continents (craters dent land and sea floor alike), before the terraces (which step them).
        # Largest field first: each finer one is cut into the ground the coarser ones left.
        for k in range(CRATER_FIELDS):
            elevation = elevation + crater_field(lattice, up, sphere - elevation, p, k)
    if p.flags & FLAG_TERRACES:
        step, sharp = layer["terrace_step"], layer["terrace_sharpness"]
        t = elevation / step
        whole = np.floor(t)
        k = np.clip((t - whole - np.float32(1) + sharp) / sharp, np.float32(0), np.float32(1))
        terraced = step * (whole + k * k * (np.float32(3) - np.float32(2) * k))
        elevation = np.where(elevation > 0, terraced, elevation)
    d = sphere - elevation
    if p.flags & FLAG_CAVES:
        depth = -d
        lo, hi = layer["cave_depth_min"], layer["cave_depth_max"]
        ramp = np.float32(0.25) * (hi - lo)
        fade = smoothstep(lo, lo + ramp, depth) * (np.float32(1) - smoothstep(hi - ramp, hi, depth))
        n1 = noise_at(lattice, p, CAVE, p.seeds[SEED_CAVE])
        n2 = noise_at(lattice, p, CAVE, p.seeds[SEED_CAVE + 1])
        tunnel = np.maximum(np.abs(n1), np.abs(n2))  # small along the crossing of two noise zero sets
        thick, reach = layer["cave_thickness"], layer["cave_reach"]
        # Continuous in depth: where fade is 0 the cave term sits below any density in the cave band,
        # so skipping it there (as the shader does above the band) changes nothing.
        floor_ = hi + thick * reach
        cave = fade * ((thick - tunnel) * reach) - (np.float32(1) - fade) * floor_
        d = np.where(depth > lo, np.maximum(d, cave), d)
    return d

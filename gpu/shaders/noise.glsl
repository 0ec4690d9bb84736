// Planet density: a sphere lifted by seeded simplex fBm. Mirrors gpu/reference_density.py step for
// step, so the numpy oracle agrees to float32 rounding. Needs the Params block (params.glsl).
//
// Noise space is reached in fixed point (see gpu/noise_params.py): q = g * scale_fixed / 2^F is an
// exact 64-bit product, split into an integer anchor and a float fraction, so precision does not
// depend on the distance from the planet centre and no double arithmetic is needed.
#include "wide_multiply.glsl"
#ifdef NO_F64
#include "float_float.glsl"
#endif

uint pcg_hash(uint v) {
    // PCG-RXS-M-XS (O'Neill 2014): a cheap, well-mixed 32-bit hash.
    uint state = v * 747796405u + 2891336453u;
    uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

// One hash per simplex corner: the wrapped cell coordinates are mixed by odd multipliers first.
uint corner_hash(uvec3 cell, uint seed) {
    const uint mask = 0xFFFFFFu;  // lattice period 2^24 cells
    uvec3 c = cell & mask;
    return pcg_hash((c.x * 0x8DA6B343u) ^ (c.y * 0xD8163841u) ^ (c.z * 0xCB1AB31Fu) ^ seed);
}

// Dot with one of Perlin's 12 cube-edge gradients (16 slots, 4 repeated), picked by the top hash
// bits with selects rather than a table or a modulo, which vector units do slowly.
float gradient_dot(uint h, vec3 x) {
    uint b = h >> 28u;
    float u = b < 8u ? x.x : x.y;
    float v = b < 4u ? x.y : ((b == 12u || b == 14u) ? x.x : x.z);
    return ((b & 1u) == 0u ? u : -u) + ((b & 2u) == 0u ? v : -v);
}

float corner(vec3 x, uvec3 cell, uint seed) {
    precise float t = max(0.5 - (x.x * x.x + x.y * x.y + x.z * x.z), 0.0);
    precise float t2 = t * t;
    precise float v = t2 * t2 * gradient_dot(corner_hash(cell, seed), x);
    return v;
}

// 3D simplex noise in [-1, 1] at anchor + f (kernel radius^2 0.5: continuous across simplex cells).
float simplex3(ivec3 anchor, vec3 f, uint seed) {
    int s = anchor.x + anchor.y + anchor.z;
    // floor(s / 3) without integer division: multiply-high by 2^32/3, then correct by one.
    int m, lo;
    mul_extended(s, 0x55555556, m, lo);
    int rest = s - 3 * m;
    m += (rest < 0 ? -1 : 0) + (rest >= 3 ? 1 : 0);
    float r = float(s - 3 * m);
    const float F3 = 1.0 / 3.0;
    const float G3 = 1.0 / 6.0;
    precise vec3 u = f + (r + (f.x + f.y + f.z)) * F3;
    vec3 fl = floor(u);
    precise vec3 x0 = f - fl + (r + (fl.x + fl.y + fl.z)) * G3;
    uvec3 cell = uvec3(anchor + m + ivec3(fl));

    // (x>=y, y>=z, z>x): the strict third comparison breaks ties (x = y = z at every lattice point),
    // which would otherwise pick a degenerate simplex (see gpu/reference_density.py).
    bvec3 g = bvec3(x0.x >= x0.y, x0.y >= x0.z, x0.z > x0.x);
    bvec3 l = not(g);
    uvec3 i1 = uvec3(g.x && l.z, g.y && l.x, g.z && l.y);
    uvec3 i2 = uvec3(g.x || l.z, g.y || l.x, g.z || l.y);

    precise float n = corner(x0, cell, seed);
    n += corner(x0 - vec3(i1) + G3, cell + i1, seed);
    n += corner(x0 - vec3(i2) + 2.0 * G3, cell + i2, seed);
    n += corner(x0 - (1.0 - 3.0 * G3), cell + uvec3(1u), seed);
    return clamp(76.0 * n, -1.0, 1.0);
}

// The gradient vector gradient_dot() dots with: u-axis and v-axis unit vectors with the same signs.
vec3 gradient_vector(uint h) {
    uint b = h >> 28u;
    vec3 u = b < 8u ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0);
    vec3 v = b < 4u ? vec3(0.0, 1.0, 0.0) : ((b == 12u || b == 14u) ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 0.0, 1.0));
    return ((b & 1u) == 0u ? u : -u) + ((b & 2u) == 0u ? v : -v);
}

// corner() and its gradient in noise space, added to `grad`: v = t^4 (g.x), dv/dx = t^4 g - 8 t^3 (g.x) x.
float corner_grad(vec3 x, uvec3 cell, uint seed, inout vec3 grad) {
    precise float t = max(0.5 - (x.x * x.x + x.y * x.y + x.z * x.z), 0.0);
    precise float t2 = t * t;
    uint h = corner_hash(cell, seed);
    float gx = gradient_dot(h, x);
    precise float v = t2 * t2 * gx;
    // hold() (params.glsl; the identity outside WebGPU): a Vulkan compiler would otherwise reorder
    // 8 * t2 * t and fuse the subtraction, an ulp off the reference.
    precise vec3 dv = (t2 * t2) * gradient_vector(h) - hold3(((hold(8.0 * t2) * t) * gx) * x);
    grad += dv;
    return v;
}

// simplex3() (the same value, bit for bit) with its analytic gradient in noise space (unclamped).
float simplex3_grad(ivec3 anchor, vec3 f, uint seed, out vec3 grad) {
    int s = anchor.x + anchor.y + anchor.z;
    int m, lo;
    mul_extended(s, 0x55555556, m, lo);
    int rest = s - 3 * m;
    m += (rest < 0 ? -1 : 0) + (rest >= 3 ? 1 : 0);
    float r = float(s - 3 * m);
    const float F3 = 1.0 / 3.0;
    const float G3 = 1.0 / 6.0;
    precise vec3 u = f + (r + (f.x + f.y + f.z)) * F3;
    vec3 fl = floor(u);
    precise vec3 x0 = f - fl + (r + (fl.x + fl.y + fl.z)) * G3;
    uvec3 cell = uvec3(anchor + m + ivec3(fl));
    bvec3 g = bvec3(x0.x >= x0.y, x0.y >= x0.z, x0.z > x0.x);
    bvec3 l = not(g);
    uvec3 i1 = uvec3(g.x && l.z, g.y && l.x, g.z && l.y);
    uvec3 i2 = uvec3(g.x || l.z, g.y || l.x, g.z || l.y);

    precise vec3 d = vec3(0.0);
    precise float n = corner_grad(x0, cell, seed, d);
    n += corner_grad(x0 - vec3(i1) + G3, cell + i1, seed, d);
    n += corner_grad(x0 - vec3(i2) + 2.0 * G3, cell + i2, seed, d);
    n += corner_grad(x0 - (1.0 - 3.0 * G3), cell + uvec3(1u), seed, d);
    grad = 76.0 * d;
    return clamp(76.0 * n, -1.0, 1.0);
}

// Noise-space point of a lattice point for channel o, as integer anchor and fraction in [0, 1).
void split_fixed(ivec3 lattice, int o, out ivec3 anchor, out vec3 frac) {
    ivec3 msb, lsb;
    mul_extended3(lattice, ivec3(scale_fixed[o]), msb, lsb);
    anchor = msb >> shift[o];
    uint mask = (1u << uint(shift[o])) - 1u;
    precise vec3 fr = vec3(uvec3(msb) & mask) * hi_scale[o] + vec3(uvec3(lsb)) * lo_scale[o];
    frac = fr;
}

// Simplex noise of a channel at a lattice point displaced by `warp` voxels (zero for none).
float noise_at(ivec3 lattice, int channel, uint seed, vec3 warp) {
    ivec3 anchor;
    vec3 frac;
    split_fixed(lattice, channel, anchor, frac);
    precise vec3 moved = frac + warp * cycles[channel];
    vec3 whole = floor(moved);
    precise vec3 rest = moved - whole;
    return simplex3(anchor + ivec3(whole), rest, seed);
}

// noise_at() with the noise-space gradient (the warp's own derivative is left out).
float noise_grad_at(ivec3 lattice, int channel, uint seed, vec3 warp, out vec3 grad) {
    ivec3 anchor;
    vec3 frac;
    split_fixed(lattice, channel, anchor, frac);
    precise vec3 moved = frac + warp * cycles[channel];
    vec3 whole = floor(moved);
    precise vec3 rest = moved - whole;
    return simplex3_grad(anchor + ivec3(whole), rest, seed, grad);
}

float smooth_step(float e0, float e1, float x) {  // written out, as gpu/reference_density.py does
    precise float t = clamp((x - e0) / (e1 - e0), 0.0, 1.0);
    precise float v = t * t * (3.0 - 2.0 * t);
    return v;
}

// smooth_step(e0, e0 + 1 / scale, x), the range's reciprocal given (as gpu/reference_density.py has it).
float scaled_step(float e0, float scale, float x) {
    precise float t = clamp((x - e0) * scale, 0.0, 1.0);
    precise float v = t * t * (3.0 - 2.0 * t);
    return v;
}

// Elevation of crater field k at a lattice point `above` units above the ground so far (core.settings
// explains the geometry). Each cell holds one crater; every crater that reaches the point lies in the
// 2x2x2 cells nearest it. In s = (distance across the local up / radius)^2 and units of the bowl depth, the
// profile is a bowl from -1 (flat floor) up to the rim height at s = 1, then the rim falling smoothly to 0
// at the reach; a crater is cut whole where its centre lies near the ground, fading out farther from it.
// Overlapping craters keep the deepest bowl and the highest rim, so neither piles up.
float crater_field(ivec3 lattice, vec3 up, float above, int k) {
    // The field fades out above and below the ground; where it is 0, no cell needs hashing.
    precise float faded = scaled_step(crater_band[k], crater_band_scale[k], abs(above));
    if (faded >= 1.0) return 0.0;
    ivec3 cell;
    vec3 f;
    split_fixed(lattice, CRATER + k, cell, f);
    uint seed = seeds[SEED_CRATER + k];
    ivec3 first = ivec3(f.x >= 0.5 ? 0 : -1, f.y >= 0.5 ? 0 : -1, f.z >= 0.5 ? 0 : -1);
    precise float height = above * crater_cells[k];  // the point's height above the ground, in cells
    precise float low = 0.0;
    precise float high = 0.0;
    // How far a centre in a cell's middle half can lie along up from the cell's middle (and some slack).
    float spread = 0.25 * (abs(up.x) + abs(up.y) + abs(up.z)) + 1e-3;
    for (int i = 0; i < CUBE_CORNERS; ++i) {  // the 2x2x2 cells
        ivec3 rel = first + ivec3(i & 1, (i >> 1) & 1, (i >> 2) & 1);
        uint h = corner_hash(uvec3(cell + rel), seed);
        precise vec3 centre = vec3(rel) + (0.25 + 0.5 * (vec3(uvec3(h, h >> 8u, h >> 16u) & uvec3(255u))
                                                          * (1.0 / 256.0)));
        precise float size = float(h >> 24u) * (1.0 / 256.0);
        precise float radius = crater_radius * (crater_smallest + (1.0 - crater_smallest) * (size * size));
        precise vec3 o = f - centre;
        precise float a = o.x * up.x + o.y * up.y + o.z * up.z;
        precise float across = max(o.x * o.x + o.y * o.y + o.z * o.z - a * a, 0.0);
        precise float r2 = radius * radius;
        precise float centre_height = abs(height - a);
        // Most cells' craters reach neither this point nor the ground near it: skip their profile.
        if (centre_height < crater_select_none && across < crater_reach2 * r2) {
            precise float s = across / r2;
            precise float bowl = (max(s, crater_floor2) - 1.0) * crater_bowl * (1.0 + crater_rim) + crater_rim;
            precise float rim = crater_rim * (1.0 - scaled_step(1.0, crater_reach_scale, s));
            precise float cut = 1.0 - scaled_step(crater_select_full, crater_select_scale, centre_height);
            precise float e = ((crater_unit[k] * radius) * (s < 1.0 ? bowl : rim)) * cut;
            low = min(low, e);
            high = max(high, e);
        }
    }
    precise float v = (low + high) * (1.0 - faded);
    return v;
}

// Signed density at an integer lattice point (level-0 voxels); negative inside. The layers follow
// gpu/reference_density.py density() line for line. LAYER_FLAGS (a #define, one compiled variant per
// combination of layers) leaves the code of disabled layers out: a plain planet runs the plain loop.
float planet_density(ivec3 lattice) {
#ifdef NO_F64
    vec2 distance = ff_lattice_distance(lattice);
    float sphere = ff_minus(distance, radius_split[0], radius_split[1]);
#else
    precise dvec3 p = dvec3(lattice) * voxel_size;
    float sphere = float(sqrt(p.x * p.x + p.y * p.y + p.z * p.z) - radius);
#endif
#if (LAYER_FLAGS & FLAG_CONTINENTS)
    // The continents first: where the sea floor is whole (land 0) the terrain is multiplied away below,
    // so its octaves (and warp) are left out, with the same result to the bit (0 times any finite
    // elevation). A loop bound, not a branch: llvmpipe runs a branch's code even when no lane takes it.
    float c = noise_at(lattice, CONTINENT, seeds[SEED_CONTINENT], vec3(0.0));
    float land = smooth_step(continent_threshold - 0.15, continent_threshold + 0.15, c);
    int terrain_octaves = land > 0.0 ? octaves : 0;
#else
    int terrain_octaves = octaves;
#endif
#if (LAYER_FLAGS & FLAG_WARP)
    vec3 warp = vec3(0.0);
    for (int i = 0; i < (terrain_octaves > 0 ? 3 : 0); ++i) {
        warp[i] = noise_at(lattice, WARP, seeds[SEED_WARP + i], vec3(0.0));
    }
    warp *= warp_voxels;
#endif
    precise float fbm = fbm_base;
#if (LAYER_FLAGS & FLAG_RIDGES)
    precise float ridge = 0.0;
#endif
#if (LAYER_FLAGS & (FLAG_EROSION | FLAG_CRATERS))
#ifdef NO_F64
    vec3 up = ff_up(lattice, distance);
#else
    precise double pr = max(sqrt(p.x * p.x + p.y * p.y + p.z * p.z), 1e-30lf);  // the centre: any up
    vec3 up = vec3(p / pr);
#endif
#endif
#if (LAYER_FLAGS & FLAG_EROSION)
    // Derivative-damped fBm (Quilez): each octave's deviation shrinks where the terrain so far is steep
    // (its slope, the undamped gradient of the elevation across the ground) and where it is low.
    precise vec3 slope = vec3(0.0);
#endif
    for (int o = 0; o < terrain_octaves; ++o) {
#if (LAYER_FLAGS & FLAG_EROSION)
        vec3 dn;
  #if (LAYER_FLAGS & FLAG_WARP)
        float n = noise_grad_at(lattice, o, seeds[o], warp, dn);
  #else
        float n = noise_grad_at(lattice, o, seeds[o], vec3(0.0), dn);
  #endif
        precise float along = slope.x * up.x + slope.y * up.y + slope.z * up.z;
        precise float steep = max(slope.x * slope.x + slope.y * slope.y + slope.z * slope.z - along * along, 0.0);
        precise float high = clamp(fbm * erosion_scale[o] + erosion_offset[o], 0.0, 1.0);
        precise float keep = (1.0 - erosion_valleys * (1.0 - high)) / (1.0 + erosion_strength * steep);
        fbm += weights[o] * (0.5 + 0.5 * (n * keep));
        slope += erosion_slope[o] * dn;
  #if (LAYER_FLAGS & FLAG_RIDGES)
        float r = 1.0 - abs(n);
        ridge += weights[o] * (r * r) * keep;
  #endif
#else
#if (LAYER_FLAGS & FLAG_WARP)
        float n = noise_at(lattice, o, seeds[o], warp);
#else
        ivec3 anchor;
        vec3 frac;
        split_fixed(lattice, o, anchor, frac);
        float n = simplex3(anchor, frac, seeds[o]);
#endif
        fbm += weights[o] * (0.5 + 0.5 * n);
#if (LAYER_FLAGS & FLAG_RIDGES)
        float r = 1.0 - abs(n);
        ridge += weights[o] * (r * r);
#endif
#endif  // FLAG_EROSION
    }
    float elevation = amplitude * max(0.0, fbm - min_height);
#if (LAYER_FLAGS & FLAG_EROSION)
    // Peaks sharp, valleys wide: the height above the plains, as a share of the most it can be, is
    // blended toward its square (slopes shrink low down and grow high up; never above the bound).
    precise float x = elevation * erosion_peaks_scale;
    precise float remap = elevation + erosion_peaks * (elevation * x - elevation);
    elevation = remap;
#endif
#if (LAYER_FLAGS & FLAG_RIDGES)
    elevation = elevation + ridge_height * ridge;
#endif
#if (LAYER_FLAGS & FLAG_CONTINENTS)
    elevation = land * elevation - (1.0 - land) * ocean_depth;
#endif
#if (LAYER_FLAGS & FLAG_EROSION)
    // Sediment: land below the plains' height flattens toward the shore, by a cubic that meets the
    // terrain above it in height and slope and never raises it (so the band bounds still hold).
    if (elevation > 0.0 && elevation < erosion_plains) {
        precise float e = elevation;
        precise float flat_ = e * e * (2.0 * erosion_plains - e) / (erosion_plains * erosion_plains);
        elevation = flat_;
    }
#endif
#if (LAYER_FLAGS & FLAG_CRATERS)
    // After the continents (craters dent land and sea floor alike), before the terraces (which step them).
    // Largest field first: each finer one is cut into the ground the coarser ones left.
    for (int k = 0; k < CRATER_FIELDS; ++k) {
        precise float cratered = elevation + crater_field(lattice, up, sphere - elevation, k);
        elevation = cratered;
    }
#endif
#if (LAYER_FLAGS & FLAG_TERRACES)
    if (elevation > 0.0) {
        precise float t = elevation / terrace_step;
        float whole = floor(t);
        precise float k = clamp((t - whole - 1.0 + terrace_sharpness) / terrace_sharpness, 0.0, 1.0);
        elevation = terrace_step * (whole + k * k * (3.0 - 2.0 * k));
    }
#endif
    float d = sphere - elevation;
#if (LAYER_FLAGS & FLAG_CAVES)
    if (-d > cave_depth_min) {
        float depth = -d;
        float ramp = 0.25 * (cave_depth_max - cave_depth_min);
        float fade = smooth_step(cave_depth_min, cave_depth_min + ramp, depth)
                   * (1.0 - smooth_step(cave_depth_max - ramp, cave_depth_max, depth));
        float n1 = noise_at(lattice, CAVE, seeds[SEED_CAVE], vec3(0.0));
        float n2 = noise_at(lattice, CAVE, seeds[SEED_CAVE + 1], vec3(0.0));
        float tunnel = max(abs(n1), abs(n2));  // small along the crossing of two noise zero sets
        // Continuous in depth: where fade is 0 the cave term is below any density of the band, so
        // skipping it above the band (the branch) changes nothing.
        float floor_ = cave_depth_max + cave_thickness * cave_reach;
        precise float cave = fade * ((cave_thickness - tunnel) * cave_reach) - (1.0 - fade) * floor_;
        d = max(d, cave);
    }
#endif
    return d;
}

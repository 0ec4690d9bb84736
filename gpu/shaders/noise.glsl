// Planet density: a sphere lifted by seeded simplex fBm. Mirrors gpu/reference_density.py step for
// step (double where it uses float64, float elsewhere), so the numpy oracle agrees to float32 rounding.
// Needs the Params block (params.glsl) declared before it.

uint pcg_hash(uint v) {
    // PCG-RXS-M-XS (O'Neill 2014): a cheap, well-mixed 32-bit hash.
    uint state = v * 747796405u + 2891336453u;
    uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

uint corner_hash(uvec3 c, uint seed) {
    const uint mask = 0xFFFFFFu;  // lattice period 2^24 cells
    uint h = pcg_hash((c.z & mask) + seed);
    h = pcg_hash((c.y & mask) + h);
    return pcg_hash((c.x & mask) + h);
}

const vec3 GRADIENTS[12] = vec3[12](
    vec3(1, 1, 0), vec3(-1, 1, 0), vec3(1, -1, 0), vec3(-1, -1, 0),
    vec3(1, 0, 1), vec3(-1, 0, 1), vec3(1, 0, -1), vec3(-1, 0, -1),
    vec3(0, 1, 1), vec3(0, -1, 1), vec3(0, 1, -1), vec3(0, -1, -1));

float corner(vec3 x, uvec3 cell, uint seed) {
    float t = max(0.5 - (x.x * x.x + x.y * x.y + x.z * x.z), 0.0);
    vec3 g = GRADIENTS[corner_hash(cell, seed) % 12u];
    float t2 = t * t;
    return t2 * t2 * (g.x * x.x + g.y * x.y + g.z * x.z);
}

// 3D simplex noise in [-1, 1], kernel radius^2 0.5 so it is continuous across simplex cells. The skew and the cell split run in double, so the fraction inside the
// cell stays exact however far from the origin q lies; the rest runs in float.
float simplex3(dvec3 q, uint seed) {
    // precise: no fused multiply-add, so the cell split rounds exactly like the numpy oracle.
    precise double s = (q.x + q.y + q.z) * (1.0LF / 3.0LF);
    precise dvec3 f = floor(q + s);
    precise double t = (f.x + f.y + f.z) * (1.0LF / 6.0LF);
    precise vec3 x0 = vec3(q - (f - t));
    uvec3 cell = uvec3(ivec3(f - 16777216.0LF * floor(f / 16777216.0LF)));

    bvec3 g = greaterThanEqual(x0.xyz, x0.yzx);  // (x>=y, y>=z, z>=x)
    bvec3 l = not(g);
    uvec3 i1 = uvec3(g.x && l.z, g.y && l.x, g.z && l.y);
    uvec3 i2 = uvec3(g.x || l.z, g.y || l.x, g.z || l.y);

    const float G3 = 1.0 / 6.0;
    float n = corner(x0, cell, seed);
    n += corner(x0 - vec3(i1) + G3, cell + i1, seed);
    n += corner(x0 - vec3(i2) + 2.0 * G3, cell + i2, seed);
    n += corner(x0 - (1.0 - 3.0 * G3), cell + uvec3(1u), seed);
    return clamp(76.0 * n, -1.0, 1.0);
}

// Signed density at an integer lattice point (level-0 voxels); negative inside.
float planet_density(ivec3 lattice) {
    dvec3 g = dvec3(lattice);
    precise dvec3 p = g * voxel_size;
    float sphere = float(sqrt(p.x * p.x + p.y * p.y + p.z * p.z) - radius);
    float fbm = 0.0;
    for (int o = 0; o < octaves; ++o) {
        precise dvec3 q = g * scales[o];
        fbm += weights[o] * (0.5 + 0.5 * simplex3(q, seeds[o]));
    }
    return sphere - amplitude * max(0.0, fbm - min_height);
}

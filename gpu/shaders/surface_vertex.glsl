// Where the surface crosses a lattice edge of `length` samples from sample s0, and its normal: linear
// interpolation of the density along the edge and of the central-difference gradients at its ends.
// Shared by emit_vertices.comp (length 1) and transition_emit.comp (coarse edges, length 2), so a coarse
// vertex is computed exactly as the coarse neighbour computes its own. Needs chunk_grid.glsl.
// T_MIN and T_MAX keep vertices off samples; with well-shaped triangles WELL_SHAPED_T_MIN and _MAX keep
// them further inside their edges, so no sliver triangles (gpu/reference_mc.py defines them).

uniform uint well_shaped;  // PlanetSettings.well_shaped_triangles

vec3 gradient(uint chunk, ivec3 s) {
    return vec3(sample_at(chunk, s + ivec3(1, 0, 0)) - sample_at(chunk, s - ivec3(1, 0, 0)),
                sample_at(chunk, s + ivec3(0, 1, 0)) - sample_at(chunk, s - ivec3(0, 1, 0)),
                sample_at(chunk, s + ivec3(0, 0, 1)) - sample_at(chunk, s - ivec3(0, 0, 1)));
}

vec3 edge_point(uint chunk, ivec3 s0, uint axis, int length, out float t) {  // in cells of the chunk
    float d0 = sample_at(chunk, s0), d1 = sample_at(chunk, s0 + length * axis_unit(axis));
    bool shaped = well_shaped != 0u;
    t = clamp(d0 / (d0 - d1), shaped ? WELL_SHAPED_T_MIN : T_MIN, shaped ? WELL_SHAPED_T_MAX : T_MAX);
    vec3 p = vec3(s0);
    p[axis] += float(length) * t;
    return p;
}

vec3 edge_normal(uint chunk, ivec3 s0, uint axis, int length, float t) {
    vec3 g0 = gradient(chunk, s0), g1 = gradient(chunk, s0 + length * axis_unit(axis));
    vec3 g = g0 + t * (g1 - g0);
    return g / sqrt(g.x * g.x + g.y * g.y + g.z * g.z);
}

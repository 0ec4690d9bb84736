// Sculpt edits on top of the terrain's density: core/edits.py states what an edit does, and this
// follows gpu/reference_edits.py operation by operation in float32 (every sum written out, `precise`
// everywhere, no built-in length/dot/smoothstep/mix), so the two backends agree bit for bit.
// Records are packed by gl_backend.py (_pack_edit_records). In a uniform block (EDITS_UNIFORM) each
// chunk's records follow one another in the order they apply, and a chunk reads its (first, count)
// range of them; in a storage buffer (EDITS_STORAGE, a batch touching more edits than a block holds)
// each record is there once and the range is of indices into them.

struct Edit {
    ivec4 anchor;  // xyz: the centre's nearest level-0 lattice point; w: op (EDIT_ADD, ...)
    ivec4 kind;  // x: shape (EDIT_SPHERE, ...); y: the roughness noise's seed (its bits)
    vec4 offset;  // xyz: centre - anchor * voxel_size; w: radius
    vec4 end;  // xyz: a capsule's end relative to the centre; w: 1 / |end|^2 (0 for a point)
    vec4 frame_u;  // xyz: local frame row u; w: strength
    vec4 frame_v;  // xyz: local frame row v; w: blend
    vec4 frame_up;  // xyz: local up (a flatten's plane normal); w: 1 / blend (0 for no blend)
    vec4 fade;  // x: fade_start, y: fade_end, z: 1 / (fade_end - fade_start); w: roughness amplitude
    vec4 box_lo;  // xyz: the edit's box, relative to the centre (outside it the density stays as it was);
                  // w: the roughness noise's cells per unit
    vec4 box_hi;
};

#if EDITS == EDITS_UNIFORM  // the batch's records fit a uniform block: llvmpipe loads those fast
layout(std140, binding = BINDING_EDIT_BLOCK) uniform EditBlock { Edit edits[MAX_UNIFORM_EDITS]; };
#else
layout(std430, binding = BINDING_EDITS) readonly buffer EditRecords { Edit edits[]; };
layout(std430, binding = BINDING_EDIT_INDICES) readonly buffer EditIndices { int edit_indices[]; };
#endif
// Per chunk of the batch: x, y: first and count into edits (EDITS_UNIFORM) or edit_indices (count 0:
// no edit reaches the chunk); z: the span of grid offsets its edits' boxes reach; w: that span grown by
// the shell skip's margin (spans packed SPAN_BITS a coordinate, lo xyz then hi xyz, each plus one).
layout(std140, binding = BINDING_EDIT_CHUNKS) uniform EditChunks { ivec4 edit_chunks[MAX_EDIT_CHUNKS]; };

bool in_span(ivec3 offset, int span) {
    const int mask = (1 << SPAN_BITS) - 1;
    ivec3 lo = ivec3(span, span >> SPAN_BITS, span >> (2 * SPAN_BITS)) & mask;
    ivec3 hi = ivec3(span >> (3 * SPAN_BITS), span >> (4 * SPAN_BITS), span >> (5 * SPAN_BITS)) & mask;
    ivec3 o = offset + 1;
    return all(greaterThanEqual(o, lo)) && all(lessThanEqual(o, hi));
}

float edit_dot(vec3 p, vec3 v) {
    precise float s = p.x * v.x + p.y * v.y + p.z * v.z;
    return s;
}

float edit_length(vec3 p) {
    precise float s = sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
    return s;
}

float smooth_min(float a, float b, float blend, float inv_blend) {
    if (inv_blend == 0.0) return min(a, b);
    precise float h = max(blend - abs(a - b), 0.0) * inv_blend;
    precise float v = min(a, b) - h * h * blend * 0.25;
    return v;
}

// Trilinear value noise in [-1, 1) at q (in cells): gpu/reference_edits.py value_noise, op for op.
float rough_value(vec3 q, uint seed) {
    precise vec3 c = floor(q);
    precise vec3 f = q - c;
    precise vec3 s = f * f * (3.0 - 2.0 * f);
    ivec3 cell = ivec3(c);
    float v[CUBE_CORNERS];
    for (int k = 0; k < CUBE_CORNERS; ++k) {
        uint h = corner_hash(uvec3(cell + ivec3(k & 1, (k >> 1) & 1, (k >> 2) & 1)), seed);
        precise float corner = float(h >> 8u) * EDIT_CORNER_UNIT - 1.0;
        v[k] = corner;
    }
    precise float x00 = v[0] + (v[1] - v[0]) * s.x;
    precise float x10 = v[2] + (v[3] - v[2]) * s.x;
    precise float x01 = v[4] + (v[5] - v[4]) * s.x;
    precise float x11 = v[6] + (v[7] - v[6]) * s.x;
    precise float y0 = x00 + (x10 - x00) * s.y;
    precise float y1 = x01 + (x11 - x01) * s.y;
    precise float r = y0 + (y1 - y0) * s.z;
    return r;
}

// A roughness's two octaves (core/edits.py): the first, and part of one at a higher frequency.
float rough_noise(vec3 q, uint seed) {
    precise vec3 q2 = q * EDIT_ROUGH_OCTAVE_SCALE;
    precise float r = rough_value(q, seed) + EDIT_ROUGH_OCTAVE_GAIN * rough_value(q2, seed ^ EDIT_ROUGH_SEED_STEP);
    return r;
}

float edit_shape(Edit e, vec3 p) {
    float radius = e.offset.w;
    precise float v;
    if (e.kind.x == EDIT_BOX) {
        precise vec3 q = vec3(abs(edit_dot(p, e.frame_u.xyz)), abs(edit_dot(p, e.frame_v.xyz)),
                              abs(edit_dot(p, e.frame_up.xyz))) - radius;
        v = edit_length(max(q, vec3(0.0))) + min(max(q.x, max(q.y, q.z)), 0.0);
    } else if (e.kind.x == EDIT_CAPSULE) {
        precise float t = clamp(edit_dot(p, e.end.xyz) * e.end.w, 0.0, 1.0);
        precise vec3 away = p - e.end.xyz * t;
        v = edit_length(away) - radius;
    } else {
        v = edit_length(p) - radius;
    }
    if (e.fade.w != 0.0) {  // rough: the surface moved by noise of the point
        precise vec3 q = p * e.box_lo.w;
        precise float rough = v - e.fade.w * rough_noise(q, uint(e.kind.y));
        v = rough;
    }
    return v;
}

int edit_slot(int n) {
#if EDITS == EDITS_UNIFORM
    return n;  // each chunk's records one after the other: no index to load lane by lane
#else
    return edit_indices[n];
#endif
}

// Whether `lattice` lies within `steps` voxels of the box of one of the range's edits that can make
// surface on its side of the band (a raise only above it, a dig only below): the shell skip must not
// give it the band's distance then (gpu/reference_edits.py explains).
bool near_edits(ivec3 lattice, ivec2 range, float steps, bool above) {
    precise float vs = voxel_size_float();
    precise float margin = steps * vs;
    for (int n = range.x; n < range.x + range.y; ++n) {
        int i = edit_slot(n);  // only the members read here are loaded, not the whole record
        int op = edits[i].anchor.w;
        if (op == (above ? EDIT_SUBTRACT : EDIT_ADD)) continue;
        precise vec3 p = vec3(lattice - edits[i].anchor.xyz) * vs - edits[i].offset.xyz;
        precise vec3 lo = edits[i].box_lo.xyz - margin;
        precise vec3 hi = edits[i].box_hi.xyz + margin;
        if (all(greaterThanEqual(p, lo)) && all(lessThanEqual(p, hi))) return true;
    }
    return false;
}

// The density d at `lattice` after the edits of one chunk's range, in order.
float apply_edits(ivec3 lattice, float d, ivec2 range) {
    precise float vs = voxel_size_float();
    precise float dens = d;
    for (int n = range.x; n < range.x + range.y; ++n) {
        int i = edit_slot(n);
        precise vec3 p = vec3(lattice - edits[i].anchor.xyz) * vs - edits[i].offset.xyz;
        // Outside the edit's box: skipped before the rest of its record is even loaded.
        if (any(lessThan(p, edits[i].box_lo.xyz)) || any(greaterThan(p, edits[i].box_hi.xyz))) continue;
        Edit e = edits[i];
        precise float shape = edit_shape(e, p);
        if (!(shape < e.fade.y)) continue;  // beyond the fade: the density as it was, bit for bit
        precise float target;
        if (e.anchor.w == EDIT_ADD) {
            target = smooth_min(dens, shape, e.frame_v.w, e.frame_up.w);
        } else if (e.anchor.w == EDIT_SUBTRACT) {
            target = -smooth_min(-dens, shape, e.frame_v.w, e.frame_up.w);
        } else {
            target = edit_dot(p, e.frame_up.xyz);  // height above the plane across the local up
        }
        precise float t = clamp((shape - e.fade.x) * e.fade.z, 0.0, 1.0);
        precise float w = e.frame_u.w * (1.0 - t * t * (3.0 - 2.0 * t));
        dens = (1.0 - w) * dens + w * target;
    }
    return dens;
}

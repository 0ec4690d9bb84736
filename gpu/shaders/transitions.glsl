// Transvoxel transition cells on the faces where a chunk meets a coarser one: the tables come from
// gpu/transvoxel_tables.py (derived there, Lengyel 2010, ch. 4) and every step mirrors
// gpu/reference_transvoxel.py. Needs chunk_grid.glsl.
#include "work_group_prefix.glsl"
layout(std430, binding = BINDING_TRANSITION_MASKS) readonly buffer TransitionMasks { uint transition_masks[]; };  // per chunk
layout(std430, binding = BINDING_TRANSITION_META) buffer TransitionMeta {
    uvec4 transition_totals;  // coarse vertices, transition triangles, 0, 0
    uvec4 transition_meta[];  // per chunk: [2c] = (coarse vertices, triangles, 0, 0), [2c+1] = first of each
};
// Per chunk and coarse edge slot: the chunk-local number of its coarse vertex (written by
// transition_count.comp for the crossed slots on transition faces only).
layout(std430, binding = BINDING_TRANSITION_SLOTS) buffer TransitionSlots { uint transition_slots[]; };
// The inverse: per chunk and coarse vertex, its slot. transition_emit.comp runs over these, every
// invocation busy, rather than over all slots looking for the few with a vertex.
layout(std430, binding = BINDING_TRANSITION_VERTEX_SLOTS) buffer TransitionVertexSlots { uint transition_vertex_slots[]; };
layout(std430, binding = BINDING_TRANSITION_TABLES) readonly buffer TransitionTables {
    int transition_table[TRANSITION_TABLE_INTS];  // transition edges, three per triangle, -1 padded
    int transition_count[TRANSITION_CASES];
};

// COARSE (coarse samples per chunk edge), COARSE_SLOTS and TRANSITION_WIDTH (of a fine cell) come from
// gpu/reference_transvoxel.py.

// Must match TEDGE_START, TEDGE_AXIS and TEDGE_LENGTH in gpu/transvoxel_tables.py (a test checks).
const ivec4 TEDGE_INFO[TRANSITION_EDGES] = ivec4[TRANSITION_EDGES](  // start sample (i, j) in the cell's face frame, axis (0 u, 1 v), length
    ivec4(0, 0, 0, 1), ivec4(1, 0, 0, 1), ivec4(0, 1, 0, 1), ivec4(1, 1, 0, 1), ivec4(0, 2, 0, 1),
    ivec4(1, 2, 0, 1), ivec4(0, 0, 1, 1), ivec4(0, 1, 1, 1), ivec4(1, 0, 1, 1), ivec4(1, 1, 1, 1),
    ivec4(2, 0, 1, 1), ivec4(2, 1, 1, 1), ivec4(0, 0, 0, 2), ivec4(0, 2, 0, 2), ivec4(0, 0, 1, 2),
    ivec4(2, 0, 1, 2));

bool is_transition_face(uint mask, uint axis, uint side) {
    return (mask & (1u << (2u * axis + side))) != 0u;
}

uvec2 face_axes(uint axis) {  // the face's (u, v) chunk axes, in increasing order
    return axis == 0u ? uvec2(1u, 2u) : (axis == 1u ? uvec2(0u, 2u) : uvec2(0u, 1u));
}

ivec3 face_point(uint axis, uint side, int u, int v) {
    uvec2 uv = face_axes(axis);
    ivec3 p = ivec3(0);
    p[axis] = int(side * CELLS);
    p[uv.x] = u;
    p[uv.y] = v;
    return p;
}

bool flips_winding(uint axis, uint side) {  // the cell frame (u, v, inward) is left-handed
    return (axis == 1u) != (side == 1u);
}

uint coarse_slot(ivec3 start, uint axis) {
    uvec3 s = uvec3(start) / 2u;
    return ((axis * COARSE + s.z) * COARSE + s.y) * COARSE + s.x;
}

ivec3 slot_start(uint slot, out uint axis) {
    axis = slot / (COARSE * COARSE * COARSE);
    uint r = slot % (COARSE * COARSE * COARSE);
    return 2 * ivec3(r % COARSE, (r / COARSE) % COARSE, r / (COARSE * COARSE));
}

// A coarse edge gets a vertex when it lies on a transition face and the surface crosses it.
bool coarse_vertex_at(uint chunk, uint mask, ivec3 start, uint axis) {
    if (start[axis] >= int(CELLS)) return false;
    bool on_face = false;
    for (uint a = 0u; a < 3u; ++a) {
        if (a == axis) continue;
        on_face = on_face || (start[a] == 0 && is_transition_face(mask, a, 0u))
                          || (start[a] == int(CELLS) && is_transition_face(mask, a, 1u));
    }
    if (!on_face) return false;
    return (sample_at(chunk, start) < 0.0) != (sample_at(chunk, start + 2 * axis_unit(axis)) < 0.0);
}

// The passes run one work group per chunk: each invocation takes a contiguous run of coarse-edge slots
// and of transition cells, so a prefix over the invocations keeps the reference's order.
const uint SLOTS_PER_INVOCATION = (COARSE_SLOTS + GROUP_SIZE - 1u) / GROUP_SIZE;
const uint CELLS_PER_FACE = (CELLS / 2u) * (CELLS / 2u);
const uint CELLS_PER_INVOCATION = 6u * CELLS_PER_FACE / GROUP_SIZE;

uint transition_case(uint chunk, uint axis, uint side, int cu, int cv) {
    uint c = 0u;
    for (int j = 0; j < 3; ++j) {
        for (int i = 0; i < 3; ++i) {
            if (sample_at(chunk, face_point(axis, side, 2 * cu + i, 2 * cv + j)) < 0.0) c |= 1u << uint(i + 3 * j);
        }
    }
    return c;
}

// Faces of a chunk that face a sibling (a chunk with the same parent): across them the neighbour has the
// same transition faces wherever it touches this chunk, so vertices there move exactly as its do.
uint sibling_faces(uint chunk) {
    ivec4 c = chunks[chunk];
    uint faces = 0u;
    for (uint a = 0u; a < 3u; ++a) {
        bool odd = ((c[a] / (int(CELLS) * c.w)) & 1) != 0;
        faces |= 1u << (2u * a + (odd ? 0u : 1u));
    }
    return faces;
}

// Cell q (0..383: face bit, then v, then u) of a chunk: its case, or -1 off the transition faces.
int cell_case(uint chunk, uint mask, uint q) {
    uint face = q / CELLS_PER_FACE, r = q % CELLS_PER_FACE;
    if ((mask & (1u << face)) == 0u) return -1;
    return int(transition_case(chunk, face / 2u, face % 2u, int(r % (CELLS / 2u)), int(r / (CELLS / 2u))));
}

// The faces (x) and chunk edges (y) across which the chunk may move the vertices it shares: the plan's
// agreement bits (lod/transitions.py) for well-shaped triangles, else the sibling faces and the edges
// between two of them.
uvec2 agreement(uint mask, uint siblings, bool shaped) {
    if (shaped) return uvec2((mask >> AGREE_FACE_SHIFT) & TRANSITION_FACE_BITS, mask >> AGREE_EDGE_SHIFT);
    uint edges = 0u;
    for (uint e = 0u; e < 3u; ++e) {
        uvec2 uv = face_axes(e);
        for (uint su = 0u; su < 2u; ++su) {
            for (uint sv = 0u; sv < 2u; ++sv) {
                bool both = (siblings & (1u << (2u * uv.x + su))) != 0u && (siblings & (1u << (2u * uv.y + sv))) != 0u;
                if (both) edges |= 1u << (4u * e + su + 2u * sv);
            }
        }
    }
    return uvec2(siblings, edges);
}

uint edge_index(int first, int second) {  // faces 2 * axis + side on different axes, first's the lower
    return 4u * uint(3 - first / 2 - second / 2) + uint(first % 2) + 2u * uint(second % 2);
}

// Lengyel's secondary position: regular vertices within a cell of a transition face move inward,
// projected onto their tangent plane. A vertex on another face stays on it and is shared with the
// chunks beyond: it moves only where their agreement bits allow, and its fade towards the other faces
// (over the last cell) is decided from what those chunks know alike (reference_transvoxel.py).
vec3 secondary_position(vec3 p, vec3 n, uint mask, uint siblings, bool shaped) {
    uvec2 agree = agreement(mask, siblings, shaped);
    vec3 delta = vec3(0.0);
    vec3 free_axes = vec3(1.0);
    uint on_faces = 0u;  // the faces without transition cells that the vertex lies on
    for (uint a = 0u; a < 3u; ++a) {
        for (uint side = 0u; side < 2u; ++side) {
            float depth = side == 0u ? p[a] : float(CELLS) - p[a];  // cells from this face
            if (is_transition_face(mask, a, side)) {
                if (depth < 1.0) delta[a] += (side == 0u ? 1.0 : -1.0) * (1.0 - depth) * TRANSITION_WIDTH;
            } else if (depth == 0.0) {
                free_axes[a] = 0.0;
                on_faces |= 1u << (2u * a + side);
            }
        }
    }
    int count = int(bitCount(on_faces)), lowest = int(findLSB(on_faces)), highest = int(findMSB(on_faces));  // int() for naga: uint there
    float fade = 1.0;
    if (count == 1 && ((agree.x >> uint(lowest)) & 1u) == 0u) fade = 0.0;
    if (count == 2 && ((agree.y >> edge_index(lowest, highest)) & 1u) == 0u) fade = 0.0;
    for (uint a = 0u; a < 3u; ++a) {
        for (uint side = 0u; side < 2u; ++side) {
            int f = int(2u * a + side);
            float depth = side == 0u ? p[a] : float(CELLS) - p[a];
            if (is_transition_face(mask, a, side) || depth == 0.0) continue;
            bool free = (siblings & (1u << uint(f))) != 0u;
            free = free || (count == 0 && ((agree.x >> uint(f)) & 1u) != 0u);
            free = free || (count == 1 && uint(lowest / 2) != a
                            && ((agree.y >> edge_index(min(lowest, f), max(lowest, f))) & 1u) != 0u);
            if (!free) fade = min(fade, depth);
        }
    }
    if (fade <= 0.0) return p;
    delta *= fade;
    float along = delta.x * n.x + delta.y * n.y + delta.z * n.z;
    vec3 shift = delta - n * along;  // Lengyel: onto the tangent plane, (I - n n^T) delta
    if (shaped) shift = mix(vec3(0.0), shift, notEqual(delta, vec3(0.0)));  // straight in, no sideways slide
    return clamp(p + shift * free_axes, vec3(0.0), vec3(float(CELLS)));
}

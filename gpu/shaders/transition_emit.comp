#version 430
// Transition pass 2: one work group per chunk with transition faces writes its coarse vertices (on the
// coarse neighbour's edges, interpolated from the same samples it uses) and its transition triangles,
// in the reference's order. Indices are chunk-local: regular vertices first, then the coarse ones.
layout(local_size_x = GROUP_SIZE) in;
#include "params.glsl"
#include "chunk_grid.glsl"
#include "sample_info.glsl"
#include "meta.glsl"
#include "transitions.glsl"
#include "surface_vertex.glsl"

layout(std430, binding = BINDING_TRANSITION_VERTICES) writeonly buffer TransitionVertices { float transition_vertices[]; };
layout(std430, binding = BINDING_TRANSITION_INDICES) writeonly buffer TransitionIndices { uint transition_indices[]; };

uniform uint chunk_count;

uint vertex_index(uint chunk, uint regular, uint axis, uint side, int cu, int cv, int edge) {
    ivec4 e = TEDGE_INFO[edge];
    ivec3 s = face_point(axis, side, 2 * cu + e.x, 2 * cv + e.y);
    uvec2 uv = face_axes(axis);
    uint edge_axis = e.z == 0 ? uv.x : uv.y;
    if (e.w == 1) {  // a fine edge: the regular vertex on it
        uint owner = sample_index(s);
        uint lower = edge_mask(sample_info[chunk * SAMPLE_COUNT + owner]) & ((1u << edge_axis) - 1u);
        return first_vertex(chunk, owner) + uint(bitCount(lower));
    }
    return regular + transition_slots[chunk * COARSE_SLOTS + coarse_slot(s, edge_axis)];
}

void main() {
    uint chunk = gl_WorkGroupID.x;
    bool overflowed = transition_totals.z != 0u;
    uint mask = chunk < chunk_count && !overflowed ? transition_masks[chunk] : 0u;
    if (mask == 0u) return;  // the same for the whole group
    uvec4 first = transition_meta[2u * chunk + 1u];
#ifdef NO_F64  // the step is a power of two: the same product in float
    float step_world = voxel_size_split[0] * float(chunks[chunk].w);
#else
    float step_world = float(voxel_size * double(chunks[chunk].w));
#endif
    uint coarse_vertices = transition_meta[2u * chunk].x;
    for (uint v = gl_LocalInvocationID.x; v < coarse_vertices; v += GROUP_SIZE) {
        uint slot = transition_vertex_slots[chunk * COARSE_SLOTS + v];
        uint axis;
        ivec3 start = slot_start(slot, axis);
        float t;
        vec3 p = edge_point(chunk, start, axis, 2, t) * step_world;
        vec3 n = edge_normal(chunk, start, axis, 2, t);
        uint o = (first.x + v) * 6u;
        transition_vertices[o] = p.x; transition_vertices[o + 1u] = p.y; transition_vertices[o + 2u] = p.z;
        transition_vertices[o + 3u] = n.x; transition_vertices[o + 4u] = n.y; transition_vertices[o + 5u] = n.z;
    }
    uint first_cell = gl_LocalInvocationID.x * CELLS_PER_INVOCATION;
    uint triangles = 0u;
    int cases[CELLS_PER_INVOCATION];  // each cell's case, read once (nine samples each)
    for (uint q = first_cell; q < first_cell + CELLS_PER_INVOCATION; ++q) {
        int c = cases[q - first_cell] = cell_case(chunk, mask, q);
        if (c >= 0) triangles += uint(transition_count[c]);
    }
    exclusive_prefix(triangles);
    uint k = (first.y + prefix_values[gl_LocalInvocationID.x]) * 3u;
    uint regular = chunk_meta[2u * chunk].x;
    for (uint q = first_cell; q < first_cell + CELLS_PER_INVOCATION; ++q) {
        int c = cases[q - first_cell];
        if (c < 0) continue;
        uint face = q / CELLS_PER_FACE, r = q % CELLS_PER_FACE;
        uint axis = face / 2u, side = face % 2u;
        int cu = int(r % (CELLS / 2u)), cv = int(r / (CELLS / 2u));
        bool flip = flips_winding(axis, side);
        for (int tri = 0; tri < transition_count[c]; ++tri) {
            uint base = uint(c) * 36u + uint(3 * tri);
            uint a = vertex_index(chunk, regular, axis, side, cu, cv, transition_table[base]);
            uint b = vertex_index(chunk, regular, axis, side, cu, cv, transition_table[base + 1u]);
            uint d = vertex_index(chunk, regular, axis, side, cu, cv, transition_table[base + 2u]);
            transition_indices[k] = a;
            transition_indices[k + 1u] = flip ? d : b;
            transition_indices[k + 2u] = flip ? b : d;
            k += 3u;
        }
    }
}

#version 430
// Transition pass 2: one invocation per chunk with transition faces writes its coarse vertices (on the
// coarse neighbour's edges, interpolated from the same samples it uses) and its transition triangles,
// in the reference's order. Indices are chunk-local: regular vertices first, then the coarse ones.
layout(local_size_x = 64) in;
#include "params.glsl"
#include "chunk_grid.glsl"
#include "sample_info.glsl"
#include "meta.glsl"
#include "transitions.glsl"
#include "surface_vertex.glsl"

layout(std430, binding = 17) writeonly buffer TransitionVertices { float transition_vertices[]; };
layout(std430, binding = 18) writeonly buffer TransitionIndices { uint transition_indices[]; };

uniform uint chunk_count;

void main() {
    uint chunk = gl_GlobalInvocationID.x;
    if (chunk >= chunk_count || transition_totals.z != 0u) return;  // z: the output overflowed
    uint mask = transition_masks[chunk];
    if (mask == 0u) return;
    uvec4 first = transition_meta[2u * chunk + 1u];
    float step_world = float(voxel_size * double(chunks[chunk].w));
    uint v = first.x;
    for (uint slot = 0u; slot < COARSE_SLOTS; ++slot) {
        uint axis;
        ivec3 start = slot_start(slot, axis);
        if (!coarse_vertex_at(chunk, mask, start, axis)) continue;
        float t;
        vec3 p = edge_point(chunk, start, axis, 2, t);
        vec3 n = edge_normal(chunk, start, axis, 2, t);
        p *= step_world;
        uint o = v * 6u;
        transition_vertices[o] = p.x; transition_vertices[o + 1u] = p.y; transition_vertices[o + 2u] = p.z;
        transition_vertices[o + 3u] = n.x; transition_vertices[o + 4u] = n.y; transition_vertices[o + 5u] = n.z;
        v += 1u;
    }
    uint regular = chunk_meta[2u * chunk].x;
    uint k = first.y * 3u;
    for (uint face = 0u; face < 6u; ++face) {
        if ((mask & (1u << face)) == 0u) continue;
        uint axis = face / 2u, side = face % 2u;
        uvec2 uv = face_axes(axis);
        bool flip = flips_winding(axis, side);
        for (int cv = 0; cv < int(CELLS / 2u); ++cv) {
            for (int cu = 0; cu < int(CELLS / 2u); ++cu) {
                uint c = transition_case(chunk, axis, side, cu, cv);
                int n = transition_count[c];
                for (int tri = 0; tri < n; ++tri) {
                    uint index[3];
                    for (int corner = 0; corner < 3; ++corner) {
                        ivec4 e = TEDGE_INFO[transition_table[c * 36u + uint(3 * tri + corner)]];
                        ivec3 s = face_point(axis, side, 2 * cu + e.x, 2 * cv + e.y);
                        uint edge_axis = e.z == 0 ? uv.x : uv.y;
                        if (e.w == 1) {
                            uint owner = sample_index(s);
                            uint lower = edge_mask(sample_info[chunk * SAMPLE_COUNT + owner]) & ((1u << edge_axis) - 1u);
                            index[corner] = first_vertex(chunk, owner) + uint(bitCount(lower));
                        } else {
                            index[corner] = regular + transition_slots[chunk * COARSE_SLOTS + coarse_slot(s, edge_axis)];
                        }
                    }
                    transition_indices[k] = index[0];
                    transition_indices[k + 1u] = flip ? index[2] : index[1];
                    transition_indices[k + 2u] = flip ? index[1] : index[2];
                    k += 3u;
                }
            }
        }
    }
}

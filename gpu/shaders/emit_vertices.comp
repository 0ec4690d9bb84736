#version 430
// Pass 6: one invocation per output vertex (indirect dispatch over the compacted list): placed by
// linear interpolation along its edge, with the normal interpolated from central-difference density
// gradients (surface_vertex.glsl). Both only read samples the neighbour chunk reads too, so vertices on
// a shared face are bit-identical in both chunks. Near a transition face the vertex then moves to its
// secondary position (transitions.glsl).
layout(local_size_x = GROUP_SIZE) in;
#include "params.glsl"
#include "chunk_grid.glsl"
#include "meta.glsl"
#include "work_lists.glsl"
#include "transitions.glsl"
#include "surface_vertex.glsl"

layout(std430, binding = BINDING_VERTICES) writeonly buffer Vertices { float vertices[]; };  // position xyz, normal xyz

uniform uint vertex_capacity;

void main() {
    uint v = item_index();
    if (v >= min(totals.x, vertex_capacity)) return;
    uvec2 item = vertex_items[v];
    uint chunk = item.x, axis = item.y & 3u;
    ivec3 s0 = sample_coords(item.y >> 2u);
    float t;
    vec3 p = edge_point(chunk, s0, axis, 1, t);
    vec3 n = edge_normal(chunk, s0, axis, 1, t);
    uint mask = transition_masks[chunk];
    if (mask != 0u) p = secondary_position(p, n, mask, sibling_faces(chunk), well_shaped != 0u);
#ifdef NO_F64  // the step is a power of two: the same product in float
    p *= voxel_size_split[0] * float(chunks[chunk].w);
#else
    p *= float(voxel_size * double(chunks[chunk].w));
#endif
    uint o = v * 6u;
    vertices[o] = p.x; vertices[o + 1u] = p.y; vertices[o + 2u] = p.z;
    vertices[o + 3u] = n.x; vertices[o + 4u] = n.y; vertices[o + 5u] = n.z;
}

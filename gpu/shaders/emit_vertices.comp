#version 430
// Pass 6: one invocation per output vertex (indirect dispatch over the compacted list): placed by
// linear interpolation along its edge, with the normal interpolated from central-difference density
// gradients. Both only read samples the neighbour chunk reads too, so vertices on a shared face are
// bit-identical in both chunks.
layout(local_size_x = 64) in;
#include "params.glsl"
#include "chunk_grid.glsl"
#include "meta.glsl"
#include "work_lists.glsl"

layout(std430, binding = 7) writeonly buffer Vertices { float vertices[]; };  // position xyz, normal xyz

uniform uint vertex_capacity;

const float T_MIN = 1.0 / 1024.0;  // keeps vertices off samples (see gpu/reference_mc.py)
const float T_MAX = 1023.0 / 1024.0;

vec3 gradient(uint chunk, ivec3 s) {
    return vec3(sample_at(chunk, s + ivec3(1, 0, 0)) - sample_at(chunk, s - ivec3(1, 0, 0)),
                sample_at(chunk, s + ivec3(0, 1, 0)) - sample_at(chunk, s - ivec3(0, 1, 0)),
                sample_at(chunk, s + ivec3(0, 0, 1)) - sample_at(chunk, s - ivec3(0, 0, 1)));
}

void main() {
    uint v = item_index();
    if (v >= min(totals.x, vertex_capacity)) return;
    uvec2 item = vertex_items[v];
    uint chunk = item.x, axis = item.y & 3u;
    ivec3 s0 = sample_coords(item.y >> 2u);
    ivec3 s1 = s0 + axis_unit(axis);
    float d0 = sample_at(chunk, s0), d1 = sample_at(chunk, s1);
    float t = clamp(d0 / (d0 - d1), T_MIN, T_MAX);
    float step_world = float(voxel_size * double(chunks[chunk].w));
    vec3 p = vec3(s0);
    p[axis] += t;
    p *= step_world;
    vec3 g0 = gradient(chunk, s0), g1 = gradient(chunk, s1);
    vec3 g = g0 + t * (g1 - g0);
    vec3 n = g / sqrt(g.x * g.x + g.y * g.y + g.z * g.z);
    uint o = v * 6u;
    vertices[o] = p.x; vertices[o + 1u] = p.y; vertices[o + 2u] = p.z;
    vertices[o + 3u] = n.x; vertices[o + 4u] = n.y; vertices[o + 5u] = n.z;
}

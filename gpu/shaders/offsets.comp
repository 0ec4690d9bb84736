#version 430
// Pass 3: where each chunk's vertices and triangles start in the batch output, and whether the output
// buffers are big enough. Batches hold at most a few hundred chunks, so one invocation suffices.
layout(local_size_x = 1) in;
#include "meta.glsl"

uniform uint chunk_count;
uniform uint vertex_capacity;
uniform uint triangle_capacity;

void main() {
    uint vertices = 0u, triangles = 0u;
    for (uint c = 0u; c < chunk_count; ++c) {
        chunk_meta[c].zw = uvec2(vertices, triangles);
        vertices += chunk_meta[c].x;
        triangles += chunk_meta[c].y;
    }
    bool overflowed = vertices > vertex_capacity || triangles > triangle_capacity;
    totals = uvec4(vertices, triangles, uint(overflowed), 0u);
}

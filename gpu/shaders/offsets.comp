#version 430
// Pass 4: where each chunk's vertices, triangles and active cells start in the batch output, whether
// the output buffers are big enough, and the indirect dispatch sizes of the emit passes.
// Batches hold at most a thousand chunks, so one invocation suffices.
layout(local_size_x = 1) in;
#include "meta.glsl"

uniform uint chunk_count;
uniform uint vertex_capacity;
uniform uint triangle_capacity;

uvec4 dispatch_for(uint items) {
    uint groups = (items + 63u) / 64u;
    uint y = max(1u, (groups + 65534u) / 65535u);
    return uvec4((groups + y - 1u) / y, y, 1u, 0u);
}

void main() {
    uvec4 running = uvec4(0u);
    for (uint c = 0u; c < chunk_count; ++c) {
        chunk_meta[2u * c + 1u] = running;
        running += chunk_meta[2u * c];
    }
    bool overflowed = running.x > vertex_capacity || running.y > triangle_capacity;
    totals = uvec4(running.x, running.y, uint(overflowed), running.z);
    vertex_dispatch = dispatch_for(min(running.x, vertex_capacity));
    cell_dispatch = dispatch_for(min(running.z, triangle_capacity));
}

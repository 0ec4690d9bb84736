#version 430
// Pass 4: where each chunk's vertices, triangles and active cells start in the batch output (and its
// transition-cell output in theirs), whether the output buffers are big enough, and the indirect
// dispatch sizes of the emit passes. Batches hold at most a thousand chunks, so one invocation suffices.
layout(local_size_x = 1) in;
#include "chunk_grid.glsl"
#include "meta.glsl"
#include "transitions.glsl"

uniform uint chunk_count;
uniform uint vertex_capacity;
uniform uint triangle_capacity;
uniform uint transition_vertex_capacity;
uniform uint transition_triangle_capacity;

uvec4 dispatch_for(uint items) {
    uint groups = (items + GROUP_SIZE - 1u) / GROUP_SIZE;
    uint y = max(1u, (groups + 65534u) / 65535u);
    return uvec4((groups + y - 1u) / y, y, 1u, 0u);
}

void main() {
    uvec4 running = uvec4(0u);
    uvec4 transition = uvec4(0u);
    for (uint c = 0u; c < chunk_count; ++c) {
        chunk_meta[2u * c + 1u] = running;
        running += chunk_meta[2u * c];
        transition_meta[2u * c + 1u] = transition;
        transition += transition_meta[2u * c];
    }
    bool transition_overflowed = transition.x > transition_vertex_capacity
                                 || transition.y > transition_triangle_capacity;
    bool overflowed = running.x > vertex_capacity || running.y > triangle_capacity || transition_overflowed;
    totals = uvec4(running.x, running.y, uint(overflowed), running.z);
    transition_totals = uvec4(transition.x, transition.y, uint(transition_overflowed), 0u);
    vertex_dispatch = dispatch_for(min(running.x, vertex_capacity));
    cell_dispatch = dispatch_for(min(running.z, triangle_capacity));
}

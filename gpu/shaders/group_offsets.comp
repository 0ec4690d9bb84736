#version 430
// Pass 3: per chunk, the exclusive prefix of its rows' totals (chunk-local first vertex, triangle and
// active cell of each row) and the chunk's totals. One invocation per chunk.
layout(local_size_x = GROUP_SIZE) in;
#include "chunk_grid.glsl"
#include "sample_info.glsl"
#include "meta.glsl"

uniform uint chunk_count;

void main() {
    uint chunk = gl_GlobalInvocationID.x;
    if (chunk >= chunk_count) return;
    uvec4 running = uvec4(0u);
    for (uint r = 0u; r < ROWS; ++r) {
        uint slot = chunk * ROWS + r;
        uvec4 count = row_sums[slot];
        row_sums[slot] = uvec4(running.xyz, count.w);
        running += uvec4(count.xyz, 0u);
    }
    chunk_meta[2u * chunk] = running;
}

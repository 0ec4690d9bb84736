#version 430
// Pass 2: one invocation per row of 17 surface samples along x classifies the whole row with bit
// operations on the packed inside bits of its four neighbouring rows (row_bits.glsl): crossed forward
// edges of every sample, configuration of every cell, and sequential counts along the row. Rows the
// surface does not touch (most of a chunk) finish after four loads.
layout(local_size_x = LOCAL_SIZE) in;
#include "chunk_grid.glsl"
#include "mc_tables.glsl"
#include "sample_info.glsl"
#include "row_bits.glsl"

void main() {
    uint row = gl_GlobalInvocationID.x;
    uint chunk = gl_WorkGroupID.y;
    if (row >= ROWS) return;
    RowBits r = row_bits(chunk, row);
    if ((r.ex | r.ey | r.ez | r.cells) == 0u) {
        row_sums[chunk * ROWS + row] = uvec4(0u);
        return;
    }
    uint base = chunk * SAMPLE_COUNT + row * SAMPLES;
    uvec3 running = uvec3(0u);
    for (uint i = 0u; i < SAMPLES; ++i) {
        uint mask = sample_edges(r, i);
        uint config = ((r.cells >> i) & 1u) != 0u ? cell_bits_config(r, i) : 0u;
        uint triangles = uint(tri_count_of(config));
        sample_info[base + i] = mask | (config << 3u);
        sample_first[base + i] = running.x;
        running += uvec3(uint(bitCount(mask)), triangles, uint(triangles > 0u));
    }
    row_sums[chunk * ROWS + row] = uvec4(running, 1u);  // w: the row has work (kept by group_offsets)
}

#version 430
// Pass 5: one invocation per row lists the row's output vertices and triangle-producing cells at
// their final positions, visiting only the set bits of the row masks, so each emit pass gets exactly
// one invocation per item.
layout(local_size_x = LOCAL_SIZE) in;
#include "chunk_grid.glsl"
#include "mc_tables.glsl"
#include "sample_info.glsl"
#include "meta.glsl"
#include "work_lists.glsl"
#include "row_bits.glsl"

uniform uint vertex_capacity;
uniform uint triangle_capacity;

void main() {
    uint row = gl_GlobalInvocationID.x;
    uint chunk = gl_WorkGroupID.y;
    if (row >= ROWS) return;
    uvec4 row_first = row_sums[chunk * ROWS + row];
    if (row_first.w == 0u) return;  // the surface does not touch this row
    RowBits r = row_bits(chunk, row);
    uvec4 chunk_first = chunk_meta[2u * chunk + 1u];
    uint v = chunk_first.x + row_first.x;
    for (uint samples = r.ex | r.ey | r.ez; samples != 0u; samples &= samples - 1u) {
        uint i = uint(findLSB(samples));
        uint mask = sample_edges(r, i);
        uint s = row * SAMPLES + i;
        for (uint axis = 0u; axis < 3u; ++axis) {
            if ((mask & (1u << axis)) == 0u) continue;
            if (v < vertex_capacity) vertex_items[v] = uvec2(chunk, (s << 2u) | axis);
            v += 1u;
        }
    }
    uint triangle = row_first.y;  // chunk-local
    uint cell = chunk_first.z + row_first.z;
    for (uint cells = r.cells; cells != 0u; cells &= cells - 1u) {
        uint i = uint(findLSB(cells));
        if (cell < triangle_capacity) cell_items[cell] = uvec4(chunk, row * SAMPLES + i, triangle, 0u);
        triangle += uint(tri_count_of(cell_bits_config(r, i)));
        cell += 1u;
    }
}

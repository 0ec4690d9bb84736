#version 430
// Pass 5: each cell writes its triangles at its prefix-sum slot, as chunk-local vertex indices.
layout(local_size_x = 64) in;
#include "chunk_grid.glsl"
#include "mc_tables.glsl"
#include "meta.glsl"

layout(std430, binding = 3) readonly buffer EdgeVertex { int edge_vertex[]; };
layout(std430, binding = 4) readonly buffer CellFirst { uint cell_first_tri[]; };
layout(std430, binding = 8) writeonly buffer Indices { uint indices[]; };

uniform uint triangle_capacity;

void main() {
    uint cell = gl_GlobalInvocationID.x;
    uint chunk = gl_WorkGroupID.y;
    if (cell >= CELL_COUNT) return;
    ivec3 c = ivec3(cell % CELLS, (cell / CELLS) % CELLS, cell / (CELLS * CELLS));
    uint config = cube_config(chunk, c);
    int n = tri_count[config];
    if (n == 0) return;
    uint first = chunk_meta[chunk].w + cell_first_tri[chunk * CELL_COUNT + cell];
    if (first + uint(n) > triangle_capacity) return;
    for (int k = 0; k < 3 * n; ++k) {
        ivec4 info = edge_info[tri_table[config * 16u + uint(k)]];
        ivec3 s = c + info.xyz;
        uint edge = ((uint(info.w) * SAMPLES + uint(s.z)) * SAMPLES + uint(s.y)) * SAMPLES + uint(s.x);
        indices[first * 3u + uint(k)] = uint(edge_vertex[chunk * EDGE_SLOTS + edge]);
    }
}

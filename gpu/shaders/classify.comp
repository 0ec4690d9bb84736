#version 430
// Pass 2: one work group per chunk counts crossed edges and triangles and turns them into chunk-local
// offsets with a prefix sum. The order (edge id, then cell id) is fixed, so output is deterministic.
layout(local_size_x = 256) in;
#include "chunk_grid.glsl"
#include "mc_tables.glsl"
#include "meta.glsl"

layout(std430, binding = 3) writeonly buffer EdgeVertex { int edge_vertex[]; };  // local index or -1
layout(std430, binding = 4) writeonly buffer CellFirst { uint cell_first_tri[]; };

shared uint partial[256];

// Exclusive prefix of `value` over the work group; `total` gets the sum.
uint exclusive_scan(uint value, out uint total) {
    uint lid = gl_LocalInvocationID.x;
    partial[lid] = value;
    barrier();
    for (uint offset = 1u; offset < 256u; offset <<= 1u) {
        uint add = lid >= offset ? partial[lid - offset] : 0u;
        barrier();
        partial[lid] += add;
        barrier();
    }
    total = partial[255];
    uint result = partial[lid] - value;
    barrier();
    return result;
}

ivec3 cell_coords(uint cell) {
    return ivec3(cell % CELLS, (cell / CELLS) % CELLS, cell / (CELLS * CELLS));
}

void main() {
    uint chunk = gl_WorkGroupID.x;
    uint lid = gl_LocalInvocationID.x;

    const uint EDGES_PER = (EDGE_SLOTS + 255u) / 256u;
    uint lo = min(lid * EDGES_PER, EDGE_SLOTS), hi = min(lo + EDGES_PER, EDGE_SLOTS);
    uint count = 0u;
    for (uint e = lo; e < hi; ++e) count += uint(edge_crossed(chunk, e));
    uint vertex_total;
    uint next = exclusive_scan(count, vertex_total);
    for (uint e = lo; e < hi; ++e) {
        edge_vertex[chunk * EDGE_SLOTS + e] = edge_crossed(chunk, e) ? int(next++) : -1;
    }

    const uint CELLS_PER = CELL_COUNT / 256u;
    uint first_cell = lid * CELLS_PER;
    uint tris = 0u;
    for (uint c = first_cell; c < first_cell + CELLS_PER; ++c) {
        tris += uint(tri_count[cube_config(chunk, cell_coords(c))]);
    }
    uint triangle_total;
    uint first = exclusive_scan(tris, triangle_total);
    for (uint c = first_cell; c < first_cell + CELLS_PER; ++c) {
        cell_first_tri[chunk * CELL_COUNT + c] = first;
        first += uint(tri_count[cube_config(chunk, cell_coords(c))]);
    }
    if (lid == 0u) chunk_meta[chunk].xy = uvec2(vertex_total, triangle_total);
}

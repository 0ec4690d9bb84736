// Batch header and per-chunk counts and offsets (written by group_offsets.comp and offsets.comp).
layout(std430, binding = BINDING_META) buffer Meta {
    uvec4 totals;  // vertices, triangles, overflowed, active cells
    uvec4 vertex_dispatch;  // indirect dispatch size of emit_vertices (x, y, 1)
    uvec4 cell_dispatch;  // indirect dispatch size of emit_triangles
    uvec4 chunk_meta[];  // per chunk: [2c] = (vertices, triangles, cells, 0), [2c+1] = first of each
};

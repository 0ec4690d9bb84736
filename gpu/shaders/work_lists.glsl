// Compacted work lists (compact.comp): one entry per output vertex and per cell with triangles, in
// output order, so the emit passes run one invocation per item with no idle SIMD lanes.
layout(std430, binding = BINDING_VERTEX_ITEMS) buffer VertexItems { uvec2 vertex_items[]; };  // chunk, sample << 2 | axis
layout(std430, binding = BINDING_CELL_ITEMS) buffer CellItems { uvec4 cell_items[]; };  // chunk, sample, first triangle

// Linear invocation index of an indirect dispatch laid out as (x <= 65535, y) groups of 64.
uint item_index() {
    return (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * GROUP_SIZE + gl_LocalInvocationID.x;
}

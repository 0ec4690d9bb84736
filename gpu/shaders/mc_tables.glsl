// Marching-cubes tables. The triangle table comes from gpu/mc_tables.py (derived there, see its
// docstring) through a uniform block: llvmpipe reads a uniform block faster than a storage buffer
// (params.glsl). The table's entries are bytes (edge + 1, 0 for the padding), sixteen to a uvec4, so
// the block (5 KB) fits the 16 KB every GL 4.3 driver must allow. The small cube geometry is constant.
layout(std140, binding = BINDING_TABLES) uniform Tables {
    uvec4 tri_table16[MC_CASES];  // cell edges + 1, three per triangle, 0 padded (16 per configuration)
    ivec4 tri_count4[MC_CASES / 4];
};
int tri_table_at(uint i) { return int((tri_table16[i >> 4u][(i >> 2u) & 3u] >> (8u * (i & 3u))) & 255u) - 1; }
int tri_count_of(uint config) { return tri_count4[config >> 2u][config & 3u]; }

// Must match CORNERS, EDGE_START and EDGE_AXIS in gpu/mc_tables.py (a test checks).
const ivec3 CORNERS[CUBE_CORNERS] = ivec3[CUBE_CORNERS](ivec3(0, 0, 0), ivec3(1, 0, 0), ivec3(1, 1, 0), ivec3(0, 1, 0),
                                  ivec3(0, 0, 1), ivec3(1, 0, 1), ivec3(1, 1, 1), ivec3(0, 1, 1));
const ivec4 EDGE_INFO[CUBE_EDGES] = ivec4[CUBE_EDGES](  // start corner offset xyz, axis
    ivec4(0, 0, 0, 0), ivec4(0, 1, 0, 0), ivec4(0, 0, 1, 0), ivec4(0, 1, 1, 0),
    ivec4(0, 0, 0, 1), ivec4(1, 0, 0, 1), ivec4(0, 0, 1, 1), ivec4(1, 0, 1, 1),
    ivec4(0, 0, 0, 2), ivec4(1, 0, 0, 2), ivec4(0, 1, 0, 2), ivec4(1, 1, 0, 2));

uint cube_config(uint chunk, ivec3 cell) {
    uint config = 0u;
    for (int c = 0; c < 8; ++c) {
        if (sample_at(chunk, cell + CORNERS[c]) < 0.0) config |= 1u << c;
    }
    return config;
}

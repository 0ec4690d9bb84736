// Marching-cubes tables. The triangle table comes from gpu/mc_tables.py (derived there, see its
// docstring) through a buffer; the small cube geometry is constant.
layout(std430, binding = 6) readonly buffer Tables {
    int tri_table[256 * 16];  // cell edges, three per triangle, -1 padded
    int tri_count[256];
};

// Must match CORNERS, EDGE_START and EDGE_AXIS in gpu/mc_tables.py (a test checks).
const ivec3 CORNERS[8] = ivec3[8](ivec3(0, 0, 0), ivec3(1, 0, 0), ivec3(1, 1, 0), ivec3(0, 1, 0),
                                  ivec3(0, 0, 1), ivec3(1, 0, 1), ivec3(1, 1, 1), ivec3(0, 1, 1));
const ivec4 EDGE_INFO[12] = ivec4[12](  // start corner offset xyz, axis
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

// Marching-cubes tables, uploaded from gpu/mc_tables.py (derived there, see its docstring).
layout(std430, binding = 6) readonly buffer Tables {
    int tri_table[256 * 16];  // cell edges, three per triangle, -1 padded
    int tri_count[256];
    ivec4 edge_info[12];  // start corner offset xyz, axis
    ivec4 corners[8];
};

uint cube_config(uint chunk, ivec3 cell) {
    uint config = 0u;
    for (int c = 0; c < 8; ++c) {
        if (sample_at(chunk, cell + corners[c].xyz) < 0.0) config |= 1u << c;
    }
    return config;
}

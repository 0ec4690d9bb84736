// One chunk's sample grid: 19^3 densities [z][y][x], the 17^3 surface samples plus a one-sample apron.
const uint CELLS = 16u;
const uint SAMPLES = 17u;
const uint GRID = 19u;
const uint GRID_POINTS = GRID * GRID * GRID;
const uint EDGE_SLOTS = 3u * SAMPLES * SAMPLES * SAMPLES;  // ((axis * 17 + k) * 17 + j) * 17 + i
const uint CELL_COUNT = CELLS * CELLS * CELLS;

layout(std430, binding = 1) readonly buffer Chunks { ivec4 chunks[]; };  // origin xyz (voxels), step
layout(std430, binding = 2) buffer Density { float density[]; };

// Density at surface sample (i, j, k) in 0..16; -1 and 17 reach into the apron.
float sample_at(uint chunk, ivec3 s) {
    return density[chunk * GRID_POINTS + uint(((s.z + 1) * int(GRID) + s.y + 1) * int(GRID) + s.x + 1)];
}

ivec3 axis_unit(uint axis) {
    return ivec3(axis == 0u, axis == 1u, axis == 2u);
}

// Start sample and axis of an edge id.
ivec3 edge_start(uint edge, out uint axis) {
    axis = edge / (SAMPLES * SAMPLES * SAMPLES);
    uint r = edge % (SAMPLES * SAMPLES * SAMPLES);
    return ivec3(r % SAMPLES, (r / SAMPLES) % SAMPLES, r / (SAMPLES * SAMPLES));
}

bool edge_crossed(uint chunk, uint edge) {
    uint axis;
    ivec3 s0 = edge_start(edge, axis);
    ivec3 s1 = s0 + axis_unit(axis);
    if (s1[axis] > int(CELLS)) return false;  // slot past the far face: no such edge
    return (sample_at(chunk, s0) < 0.0) != (sample_at(chunk, s1) < 0.0);
}

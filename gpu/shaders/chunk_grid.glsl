// One chunk's sample grid: GRID^3 densities [z][y][x], the SAMPLES^3 surface samples plus a one-sample
// apron (the sizes come from gpu/layout.py through gpu/shader_constants.py). Sample
// s = (k * SAMPLES + j) * SAMPLES + i owns its three forward edges and, when i, j, k < CELLS, the cell
// above. Grid rows run along x: row = (z + 1) * GRID + (y + 1).


layout(std430, binding = BINDING_CHUNKS) readonly buffer Chunks { ivec4 chunks[]; };  // origin xyz (voxels), step
layout(std430, binding = BINDING_DENSITY) buffer Density { float density[]; };
// Inside bits per grid row: bit b is grid x index b (surface sample i is bit i + 1), written by
// density.comp so classification works on whole rows with bit operations.
layout(std430, binding = BINDING_SIGNS) buffer Signs { uint signs[]; };

uint sign_row(uint chunk, int j, int k) {  // surface-sample row (j, k), -1..17 reaching the apron
    return signs[chunk * GRID_ROWS + uint((k + 1) * int(GRID) + j + 1)];
}

// Where the density of sample (i, j, k) lies: 0..16 surface samples, -1 and 17 the apron.
uint grid_index(uint chunk, ivec3 s) {
    return chunk * GRID_POINTS + uint(((s.z + 1) * int(GRID) + s.y + 1) * int(GRID) + s.x + 1);
}

// Density at surface sample (i, j, k) in 0..16; -1 and 17 reach into the apron.
float sample_at(uint chunk, ivec3 s) {
    return density[grid_index(chunk, s)];
}

ivec3 sample_coords(uint s) {
    return ivec3(s % SAMPLES, (s / SAMPLES) % SAMPLES, s / (SAMPLES * SAMPLES));
}

uint sample_index(ivec3 p) {
    return (uint(p.z) * SAMPLES + uint(p.y)) * SAMPLES + uint(p.x);
}

ivec3 axis_unit(uint axis) {
    return ivec3(axis == 0u, axis == 1u, axis == 2u);
}

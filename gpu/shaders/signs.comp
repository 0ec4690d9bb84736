#version 430
// Pass 1b: pack each grid row's inside bits (density < 0) into one word, so classification can work
// on whole rows with bit operations.
layout(local_size_x = LOCAL_SIZE) in;
#include "chunk_grid.glsl"

void main() {
    uint row = gl_GlobalInvocationID.x;
    uint chunk = gl_WorkGroupID.y;
    if (row >= GRID_ROWS) return;
    uint base = chunk * GRID_POINTS + row * GRID;
    uint inside = 0u;
    for (uint x = 0u; x < GRID; ++x) inside |= uint(density[base + x] < 0.0) << x;
    signs[chunk * GRID_ROWS + row] = inside;
}

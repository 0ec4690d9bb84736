#version 430
// Pass 1b: pack each grid row's inside bits (density < 0) into one word, so the apron pass and
// classification can work on whole rows with bit operations.
layout(local_size_x = LOCAL_SIZE) in;
#include "chunk_grid.glsl"

uniform uint first_chunk;  // the batch's chunks from here on (y, work group)

void main() {
    uint row = gl_GlobalInvocationID.x;
    uint chunk = first_chunk + gl_WorkGroupID.y;
    if (row >= GRID_ROWS) return;
    uint base = chunk * GRID_POINTS + row * GRID;
    uint inside = 0u;
    for (uint x = 0u; x < GRID; ++x) inside |= uint(density[base + x] < 0.0) << x;
    signs[chunk * GRID_ROWS + row] = inside;
}

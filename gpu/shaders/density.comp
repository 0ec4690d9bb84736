#version 430
// Pass 1: the density grid of every chunk in the batch. x: grid point, y (work group): chunk.
layout(local_size_x = LOCAL_SIZE) in;
#include "params.glsl"
#include "noise.glsl"
#include "chunk_grid.glsl"

void main() {
    uint s = gl_GlobalInvocationID.x;
    uint chunk = gl_WorkGroupID.y;
    if (s >= GRID_POINTS) return;
    ivec4 info = chunks[chunk];
    ivec3 offset = ivec3(s % GRID, (s / GRID) % GRID, s / (GRID * GRID)) - 1;
    density[chunk * GRID_POINTS + s] = planet_density(info.xyz + offset * info.w);
}

#version 430
// Pass 1: the density of every surface sample (17^3 a chunk) of every chunk in the batch; apron.comp
// then adds the apron samples that normals read. x: surface sample, y (work group): chunk.
layout(local_size_x = LOCAL_SIZE) in;
#include "chunk_grid.glsl"
#include "chunk_density.glsl"

void main() {
    uint s = gl_GlobalInvocationID.x;
    uint chunk = gl_WorkGroupID.y;
    if (s >= SAMPLE_COUNT) return;
    ivec4 info = chunks[chunk];
    ivec3 offset = sample_coords(s);
    density[grid_index(chunk, offset)] = chunk_density(chunk, offset, info.xyz + offset * info.w, info.w);
}

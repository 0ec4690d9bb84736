// Per-chunk counts and offsets. totals = (vertices, triangles, overflowed, 0) for the whole batch.
layout(std430, binding = 5) buffer Meta {
    uvec4 totals;
    uvec4 chunk_meta[];  // vertex count, triangle count, first vertex, first triangle
};

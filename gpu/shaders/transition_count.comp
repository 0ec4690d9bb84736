#version 430
// Transition pass 1: one invocation per chunk with transition faces numbers the crossed coarse edges on
// those faces (by slot, as the reference does) and counts the transition cells' triangles. offsets.comp
// then places each chunk's transition output in the batch.
layout(local_size_x = 64) in;
#include "chunk_grid.glsl"
#include "transitions.glsl"

uniform uint chunk_count;

void main() {
    uint chunk = gl_GlobalInvocationID.x;
    if (chunk >= chunk_count) return;
    uint mask = transition_masks[chunk];
    uvec4 counts = uvec4(0u);
    if (mask != 0u) {
        for (uint slot = 0u; slot < COARSE_SLOTS; ++slot) {
            uint axis;
            ivec3 start = slot_start(slot, axis);
            if (coarse_vertex_at(chunk, mask, start, axis)) {
                transition_slots[chunk * COARSE_SLOTS + slot] = counts.x;
                counts.x += 1u;
            }
        }
        for (uint face = 0u; face < 6u; ++face) {
            if ((mask & (1u << face)) == 0u) continue;
            for (int cv = 0; cv < int(CELLS / 2u); ++cv) {
                for (int cu = 0; cu < int(CELLS / 2u); ++cu) {
                    counts.y += uint(transition_count[transition_case(chunk, face / 2u, face % 2u, cu, cv)]);
                }
            }
        }
    }
    transition_meta[2u * chunk] = counts;
}

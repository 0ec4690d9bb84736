#version 430
// Transition pass 1: one work group per chunk with transition faces numbers the crossed coarse edges on
// those faces (by slot, as the reference does) and counts the transition cells' triangles. offsets.comp
// then places each chunk's transition output in the batch.
layout(local_size_x = GROUP_SIZE) in;
#include "chunk_grid.glsl"
#include "transitions.glsl"

uniform uint chunk_count;

void main() {
    uint chunk = gl_WorkGroupID.x;
    uint mask = chunk < chunk_count ? transition_masks[chunk] : 0u;
    if (mask == 0u) {  // the same for the whole group, so no barrier is skipped by some only
        if (chunk < chunk_count && gl_LocalInvocationID.x == 0u) transition_meta[2u * chunk] = uvec4(0u);
        return;
    }
    uint first_slot = gl_LocalInvocationID.x * SLOTS_PER_INVOCATION;
    uint end_slot = min(first_slot + SLOTS_PER_INVOCATION, COARSE_SLOTS);
    uint hits = 0u, more = 0u;  // which of this invocation's slots have a coarse vertex (at most 35)
    for (uint slot = first_slot; slot < end_slot; ++slot) {
        uint axis;
        ivec3 start = slot_start(slot, axis);
        if (coarse_vertex_at(chunk, mask, start, axis)) {
            uint i = slot - first_slot;
            if (i < 32u) hits |= 1u << i; else more |= 1u << (i - 32u);
        }
    }
    uint vertices = uint(bitCount(hits) + bitCount(more));
    uint triangles = 0u;
    uint first_cell = gl_LocalInvocationID.x * CELLS_PER_INVOCATION;
    for (uint q = first_cell; q < first_cell + CELLS_PER_INVOCATION; ++q) {
        int c = cell_case(chunk, mask, q);
        if (c >= 0) triangles += uint(transition_count[c]);
    }
    uint total_triangles = exclusive_prefix(triangles);
    uint total_vertices = exclusive_prefix(vertices);
    uint v = prefix_values[gl_LocalInvocationID.x];
    for (uint slot = first_slot; slot < end_slot; ++slot) {
        uint i = slot - first_slot;
        if (((i < 32u ? hits >> i : more >> (i - 32u)) & 1u) != 0u) {
            transition_slots[chunk * COARSE_SLOTS + slot] = v;
            transition_vertex_slots[chunk * COARSE_SLOTS + v] = slot;
            v += 1u;
        }
    }
    if (gl_LocalInvocationID.x == 0u) transition_meta[2u * chunk] = uvec4(total_vertices, total_triangles, 0u, 0u);
}

#version 430
// Pass 7: one invocation per triangle-producing cell (indirect dispatch over the compacted list)
// writes its triangles as chunk-local vertex indices. A cell edge's vertex is the owning sample's
// first vertex plus the number of its crossed edges on lower axes.
layout(local_size_x = GROUP_SIZE) in;
#include "chunk_grid.glsl"
#include "mc_tables.glsl"
#include "sample_info.glsl"
#include "meta.glsl"
#include "work_lists.glsl"

layout(std430, binding = BINDING_INDICES) writeonly buffer Indices { uint indices[]; };

uniform uint triangle_capacity;

void main() {
    uint id = item_index();
    if (id >= min(totals.w, triangle_capacity)) return;
    uvec4 item = cell_items[id];  // chunk, sample, chunk-local first triangle
    uint chunk = item.x;
    uint config = cell_config(sample_info[chunk * SAMPLE_COUNT + item.y]);
    int n = tri_count_of(config);
    uint first = chunk_meta[2u * chunk + 1u].y + item.z;
    if (first + uint(n) > triangle_capacity) return;
    ivec3 c = sample_coords(item.y);
    for (int k = 0; k < 3 * n; ++k) {
        ivec4 edge = EDGE_INFO[tri_table_at(config * 16u + uint(k))];  // start offset xyz, axis
        uint owner = sample_index(c + edge.xyz);
        uint lower = edge_mask(sample_info[chunk * SAMPLE_COUNT + owner]) & ((1u << uint(edge.w)) - 1u);
        indices[first * 3u + uint(k)] = first_vertex(chunk, owner) + uint(bitCount(lower));
    }
}

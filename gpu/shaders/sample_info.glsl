// Per-sample classification written by classify.comp: bits 0-2 crossed forward edges (x, y, z),
// bits 3-10 the marching-cubes configuration of the sample's cell (0 where it has none).
layout(std430, binding = BINDING_SAMPLE_INFO) buffer SampleInfo { uint sample_info[]; };
// Per row of 17 samples (fixed j, k; row = k * 17 + j): first its (vertices, triangles, active cells)
// totals, then (after group_offsets.comp) the chunk-local index of its first of each; w is 1 where the
// row has any work. Rows with w = 0 leave their sample_info and sample_first unwritten.
layout(std430, binding = BINDING_ROW_SUMS) buffer RowSums { uvec4 row_sums[]; };
// Per sample: its first vertex within its row.
layout(std430, binding = BINDING_SAMPLE_FIRST) buffer SampleFirst { uint sample_first[]; };


uint edge_mask(uint info) { return info & 7u; }
uint cell_config(uint info) { return (info >> 3u) & 255u; }

// Chunk-local first vertex of a sample; valid after group_offsets.comp.
uint first_vertex(uint chunk, uint s) {
    return row_sums[chunk * ROWS + s / SAMPLES].x + sample_first[chunk * SAMPLE_COUNT + s];
}

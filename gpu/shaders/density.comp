#version 430
// Pass 1: the density of every surface sample (17^3 a chunk) of every chunk in the batch; apron.comp
// then adds the apron samples that normals read. One work group per slice of SLICE_ROWS sample rows
// of a chunk (x: slice, y: chunk).
// Vector units run neighbouring invocations in lock step and pay for a branch in every lane unless none
// takes it (llvmpipe runs even the code no lane takes). So the samples beyond the shell get their
// distance to it first, the others are listed, and the noise then runs over the list with every lane
// busy, neighbouring lanes on neighbouring samples. Last, each invocation packs its rows' inside bits
// (chunk_grid.glsl Signs) from what it and the list found: the sign pass has nothing left to do.
layout(local_size_x = GROUP_SIZE) in;
#include "chunk_grid.glsl"
#include "chunk_density.glsl"
#include "work_group_prefix.glsl"

const uint SLICE = uint(SLICE_ROWS);  // from gl_backend.py (CPU_SLICE_ROWS, GPU_SLICE_ROWS)
const uint ROWS_PER_INVOCATION = (SLICE + GROUP_SIZE - 1u) / GROUP_SIZE;

shared uint noise_bits[SLICE];  // per row of the slice: bit i, sample i needs the noise
shared uint listed[SLICE * SAMPLES];  // the samples that need the noise: row << 5 | i, bit 31 inside
shared uint inside_rows[SLICE];  // per row of the slice: bit i, sample i is inside (density < 0)

ivec3 row_sample(uint row, uint i) { return ivec3(int(i), int(row % SAMPLES), int(row / SAMPLES)); }

void main() {
    uint chunk = gl_WorkGroupID.y;
    uint first_row = gl_WorkGroupID.x * SLICE;
    uint rows = min(SLICE, ROWS - first_row);
    ivec4 info = chunks[chunk];
    // Each invocation takes a run of rows, so the list keeps the rows' order.
    uint own = min(gl_LocalInvocationID.x * ROWS_PER_INVOCATION, rows);
    uint own_end = min(own + ROWS_PER_INVOCATION, rows);
    uint count = 0u;
    for (uint r = own; r < own_end; ++r) {
        uint bits = 0u;
        uint inside = 0u;
        for (uint i = 0u; i < SAMPLES; ++i) {
            ivec3 offset = row_sample(first_row + r, i);
            float value;
            if (shell_value(chunk, offset, info.xyz + offset * info.w, info.w, value)) {
                density[grid_index(chunk, offset)] = value;
                inside |= uint(value < 0.0) << i;
            } else {
                bits |= 1u << i;
            }
        }
        noise_bits[r] = bits;
        inside_rows[r] = inside;
        count += uint(bitCount(bits));
    }
    uint total = exclusive_prefix(count);
    uint own_first = prefix_values[gl_LocalInvocationID.x];  // this invocation's rows' entries follow
    uint at = own_first;
    for (uint r = own; r < own_end; ++r) {
        for (uint bits = noise_bits[r]; bits != 0u; bits &= bits - 1u) listed[at++] = (r << 5u) | uint(findLSB(bits));
    }
    barrier();
    for (uint n = gl_LocalInvocationID.x; n < total; n += GROUP_SIZE) {
        uint item = listed[n];
        ivec3 offset = row_sample(first_row + (item >> 5u), item & 31u);
        float value = noise_density(chunk, offset, info.xyz + offset * info.w);
        density[grid_index(chunk, offset)] = value;
        listed[n] = item | (uint(value < 0.0) << 31u);  // each entry has one lane: no race
    }
    barrier();
    for (uint n = own_first; n < at; ++n) {
        uint item = listed[n];
        uint r = (item & 0x7FFFFFFFu) >> 5u;
        inside_rows[r] |= (item >> 31u) << (item & 31u);
    }
    for (uint r = own; r < own_end; ++r) {
        uint row = first_row + r;  // the surface row (j, k) = (row % SAMPLES, row / SAMPLES): grid x 1..17
        signs[chunk * GRID_ROWS + (row / SAMPLES + 1u) * GRID + row % SAMPLES + 1u] = inside_rows[r] << 1u;
    }
}

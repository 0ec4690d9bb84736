#version 430
// Pass 1c: the apron samples a normal reads, once density.comp has the surface samples and signs.comp
// their inside bits; the rest of the apron stays 0 (gl_backend.py clears it), which no vertex reads.
// One work group per chunk. A normal is the central-difference gradient at both ends of a crossed edge,
// one step long for the regular cells and two along a transition face for the coarse ones; so the apron
// sample beyond a face sample is read only where a sample one or two steps from that face sample, along
// any axis, has the other sign. Those (about a tenth of the apron's faces) are listed in shared memory
// first, so every lane of the noise has work. gpu/reference.py (apron_read) follows the same rule.
layout(local_size_x = GROUP_SIZE) in;
#include "chunk_grid.glsl"
#include "chunk_density.glsl"
#include "work_group_prefix.glsl"

const uint ROW_BITS = (1u << SAMPLES) - 1u;
const uint FAR = SAMPLES - 1u;  // the far face's sample index

shared uint inside_bits[ROWS];  // per row (j, k) of surface samples: bit i, sample i is inside
shared uint listed[APRON_POINTS];  // the apron points to compute, packed by pack_point

uint pack_point(int x, int y, int z) { return uint(x + 1) | (uint(y + 1) << 8u) | (uint(z + 1) << 16u); }
ivec3 unpack_point(uint p) { return ivec3(int(p & 255u), int((p >> 8u) & 255u), int(p >> 16u)) - 1; }

// Bit i: sample (i, j, k) has a sample of the other sign one or two steps away along some axis.
uint row_ends(uint j, uint k) {
    uint w = inside_bits[k * SAMPLES + j];
    uint d1 = (w ^ (w >> 1u)) & (ROW_BITS >> 1u);  // bit i: samples i and i + 1 differ
    uint d2 = (w ^ (w >> 2u)) & (ROW_BITS >> 2u);
    uint ends = d1 | (d1 << 1u) | d2 | (d2 << 2u);
    for (int d = -2; d <= 2; ++d) {
        int jj = int(j) + d, kk = int(k) + d;
        if (d != 0 && jj >= 0 && jj <= int(FAR)) ends |= w ^ inside_bits[k * SAMPLES + uint(jj)];
        if (d != 0 && kk >= 0 && kk <= int(FAR)) ends |= w ^ inside_bits[uint(kk) * SAMPLES + j];
    }
    return ends & ROW_BITS;
}

// The apron points beyond row (j, k)'s face samples that normals read: counted, or listed from `at`.
// Off the y and z faces only the row's ends (x = 0 and 16) lie on a face.
uint row_points(uint j, uint k, bool list, uint at) {
    bool yz_face = j == 0u || j == FAR || k == 0u || k == FAR;
    uint ends = row_ends(j, k) & (yz_face ? ROW_BITS : (1u | (1u << FAR)));
    uint count = 0u;
    while (ends != 0u) {
        uint i = uint(findLSB(ends));
        ends &= ends - 1u;
        // Beyond each face the sample lies on: x = -1 or 17, y = -1 or 17, z = -1 or 17.
        int x = int(i), y = int(j), z = int(k);
        bvec3 lo = bvec3(i == 0u, j == 0u, k == 0u), hi = bvec3(i == FAR, j == FAR, k == FAR);
        if (lo.x || hi.x) { if (list) listed[at + count] = pack_point(lo.x ? -1 : int(SAMPLES), y, z); count += 1u; }
        if (lo.y || hi.y) { if (list) listed[at + count] = pack_point(x, lo.y ? -1 : int(SAMPLES), z); count += 1u; }
        if (lo.z || hi.z) { if (list) listed[at + count] = pack_point(x, y, lo.z ? -1 : int(SAMPLES)); count += 1u; }
    }
    return count;
}

#if SHELL_SKIP_STEPS < 0
// Noise everywhere (GlBackend(shell_skip_steps=None)): the whole apron, point p of the 6 faces of
// SAMPLES^2, then the 12 edges of SAMPLES, then the 8 corners.
int apron_side(bool far) { return far ? int(SAMPLES) : -1; }

ivec3 apron_point(uint p) {
    const uint FACE_SAMPLES = SAMPLES * SAMPLES, FACE_POINTS = 6u * FACE_SAMPLES, EDGE_POINTS = 12u * SAMPLES;
    ivec3 a = ivec3(0);
    if (p < FACE_POINTS) {  // face p / FACE_SAMPLES: its axis, then its side
        uint face = p / FACE_SAMPLES, r = p % FACE_SAMPLES, axis = face / 2u;
        a[axis] = apron_side(face % 2u == 1u);
        a[(axis + 1u) % 3u] = int(r % SAMPLES);
        a[(axis + 2u) % 3u] = int(r / SAMPLES);
        return a;
    }
    uint q = p - FACE_POINTS;
    if (q < EDGE_POINTS) {  // along axis e / 4, beyond the other two as the bits of e % 4 say
        uint e = q / SAMPLES, axis = e / 4u;
        a[axis] = int(q % SAMPLES);
        a[(axis + 1u) % 3u] = apron_side((e & 1u) != 0u);
        a[(axis + 2u) % 3u] = apron_side((e & 2u) != 0u);
        return a;
    }
    uint c = q - EDGE_POINTS;
    return ivec3(apron_side((c & 1u) != 0u), apron_side((c & 2u) != 0u), apron_side((c & 4u) != 0u));
}

void main() {
    uint chunk = gl_WorkGroupID.x;
    ivec4 info = chunks[chunk];
    for (uint p = gl_LocalInvocationID.x; p < APRON_POINTS; p += GROUP_SIZE) {
        ivec3 a = apron_point(p);
        density[grid_index(chunk, a)] = chunk_density(chunk, a, info.xyz + a * info.w, info.w);
    }
}
#else
void main() {
    uint chunk = gl_WorkGroupID.x;
    ivec4 info = chunks[chunk];
    for (uint r = gl_LocalInvocationID.x; r < ROWS; r += GROUP_SIZE) {
        inside_bits[r] = (sign_row(chunk, int(r % SAMPLES), int(r / SAMPLES)) >> 1u) & ROW_BITS;
    }
    barrier();
    uint count = 0u;
    for (uint r = gl_LocalInvocationID.x; r < ROWS; r += GROUP_SIZE) count += row_points(r % SAMPLES, r / SAMPLES, false, 0u);
    uint total = exclusive_prefix(count);
    uint at = prefix_values[gl_LocalInvocationID.x];
    for (uint r = gl_LocalInvocationID.x; r < ROWS; r += GROUP_SIZE) at += row_points(r % SAMPLES, r / SAMPLES, true, at);
    barrier();
    for (uint n = gl_LocalInvocationID.x; n < total; n += GROUP_SIZE) {
        ivec3 a = unpack_point(listed[n]);
        density[grid_index(chunk, a)] = chunk_density(chunk, a, info.xyz + a * info.w, info.w);
    }
}
#endif

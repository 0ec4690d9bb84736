// The 64-bit product of two ints as (high, low) words: imulExtended where the GLSL has it (GL 4.3);
// naga (the wgpu backend, gpu/naga_source.py) does not, so there it is built from 16-bit parts, which
// gives the same bits. A signed product's high word is the unsigned one less each negative factor's
// partner (two's complement).
#ifdef WGPU
int high_word(int a, int b) {
    uint ua = uint(a), ub = uint(b);
    uint a0 = ua & 0xFFFFu, a1 = ua >> 16u, b0 = ub & 0xFFFFu, b1 = ub >> 16u;
    uint cross1 = a1 * b0, cross0 = a0 * b1;
    uint middle = ((a0 * b0) >> 16u) + (cross1 & 0xFFFFu) + (cross0 & 0xFFFFu);
    uint high = a1 * b1 + (cross1 >> 16u) + (cross0 >> 16u) + (middle >> 16u);
    return int(high - (a < 0 ? ub : 0u) - (b < 0 ? ua : 0u));
}
void mul_extended(int a, int b, out int msb, out int lsb) {
    msb = high_word(a, b);
    lsb = a * b;
}
void mul_extended3(ivec3 a, ivec3 b, out ivec3 msb, out ivec3 lsb) {
    msb = ivec3(high_word(a.x, b.x), high_word(a.y, b.y), high_word(a.z, b.z));
    lsb = a * b;
}
#else
void mul_extended(int a, int b, out int msb, out int lsb) { imulExtended(a, b, msb, lsb); }
void mul_extended3(ivec3 a, ivec3 b, out ivec3 msb, out ivec3 lsb) { imulExtended(a, b, msb, lsb); }
#endif

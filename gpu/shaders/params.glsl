// Planet and noise constants for one batch. The members come from the field table in
// gpu/noise_params.py (PARAMS_BLOCK), which gl_backend.py packs from as well, so the two cannot drift.
// Channels 0..MAX_OCTAVES-1 are the octaves, then CONTINENT, WARP, CAVE and CRATER (large, fine); seeds
// likewise, with SEED_WARP (x, y, z), SEED_CAVE (two fields) and SEED_CRATER (large, fine).
// A uniform block, not a storage buffer: llvmpipe loads from a storage buffer lane by lane, even where
// every lane reads the same constant, and the noise loop reads six per octave (docs/performance.md).
// std140 gives each element of a scalar array a 16-byte slot.
layout(std140, binding = BINDING_PARAMS) uniform Params {
#include "params_block.glsl"
};

// An identity the compiler cannot see through (an XOR with the block's zero). WebGPU has no `precise`,
// and its compilers may rewrite float arithmetic as if it were exact (Mesa folds s - a with s = a + b
// into b): a rounded value an algorithm relies on is held. GL has `precise`, and needs none.
#ifdef WGPU
float hold(float x) { return uintBitsToFloat(floatBitsToUint(x) ^ zero); }
vec3 hold3(vec3 x) { return uintBitsToFloat(floatBitsToUint(x) ^ uvec3(zero)); }
#else
float hold(float x) { return x; }
vec3 hold3(vec3 x) { return x; }
#endif

// The voxel size rounded to float: the same value with doubles or without (NO_F64, its split's hi part).
#ifdef NO_F64
float voxel_size_float() { return voxel_size_split[0]; }
#else
float voxel_size_float() { return float(voxel_size); }
#endif

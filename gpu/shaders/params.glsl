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

// Planet and noise constants for one batch; packed by gpu/gl_backend.py (_pack_params) from
// gpu/noise_params.py, which documents each field. Channels 0-15 are the octaves, then the continent
// mask (16), the warp field (17) and the caves (18).
// A uniform block, not a storage buffer: llvmpipe loads from a storage buffer lane by lane, even where
// every lane reads the same constant, and the noise loop reads six per octave. As a uniform block the
// density pass ran 2.7 times as fast there (10 against 27 ms for 23 chunks, README "Measured here").
// std140 gives each element of a scalar array a 16-byte slot (gl_backend._std140_array).
layout(std140, binding = 0) uniform Params {
    double voxel_size;
    double radius;
    double inner_radius;  // the shell that holds all surface (gpu/noise_params.py, SHELL_SKIP_STEPS)
    double outer_radius;
    int scale_fixed[19];
    int shift[19];
    float hi_scale[19];
    float lo_scale[19];
    float cycles[19];
    uint seeds[22];  // octaves, continent, warp x/y/z, cave a/b
    float weights[16];
    float fbm_base;
    float amplitude;
    float min_height;
    int octaves;
    int flags;  // the layer bit mask; the shader is compiled per mask (LAYER_FLAGS), see noise.glsl
    float continent_threshold;
    float ocean_depth;
    float ridge_height;
    float warp_voxels;
    float terrace_step;
    float terrace_sharpness;
    float cave_thickness;
    float cave_reach;
    float cave_depth_min;
    float cave_depth_max;
};

const int CONTINENT = 16, WARP = 17, CAVE = 18;
const int SEED_CONTINENT = 16, SEED_WARP = 17, SEED_CAVE = 20;
// Layer bits (gpu/noise_params.py FLAG_*): continents 1, ridges 2, warp 4, terraces 8, caves 16.

// Planet and noise constants for one batch; packed by gpu/gl_backend.py (_pack_params) from
// gpu/noise_params.py, which documents each field.
layout(std430, binding = 0) readonly buffer Params {
    double voxel_size;
    double radius;
    int scale_fixed[16];
    int shift[16];
    float hi_scale[16];
    float lo_scale[16];
    uint seeds[16];
    float weights[16];
    float fbm_base;
    float amplitude;
    float min_height;
    int octaves;
};

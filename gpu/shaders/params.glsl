// Planet and noise constants for one batch; packed by gpu/gl_backend.py (_pack_params).
layout(std430, binding = 0) readonly buffer Params {
    double scales[16];  // lattice -> noise space, per octave
    double voxel_size;
    double radius;
    uint seeds[16];
    float weights[16];
    float amplitude;
    float min_height;
    int octaves;
};

// The density of one sample of a chunk of the batch, shared by density.comp (the surface samples) and
// apron.comp (the apron samples normals read). Needs the Chunks and Density blocks (chunk_grid.glsl).
#include "params.glsl"
#include "noise.glsl"
#if EDITS  // 0: no chunk of the batch has an edit, and this variant has no edit code at all
#include "edits.glsl"
#endif

// Farther than SHELL_SKIP_STEPS sample steps outside the shell that holds all surface, no vertex reads
// a sample's value, only its sign: the distance to the shell has that sign and costs no noise
// (gpu/noise_params.py explains the margin; gpu/reference.py does the same). Edits reach outside the
// shell: a sample as near one of its chunk's edits' boxes gets the noise too (the same margin), and the
// edits then apply in order; every sample the skip leaves alone is outside every box, so they leave it.
// shell_value says whether a sample skips the noise, and gives it its distance to the shell then;
// noise_density is the density where it does not; chunk_density is the two together.
bool shell_value(uint chunk, ivec3 offset, ivec3 lattice, int step, out float value) {
    value = 0.0;
#if SHELL_SKIP_STEPS >= 0  // -1: noise everywhere (GlBackend(shell_skip_steps=None))
#ifdef NO_F64  // float-float distances (float_float.glsl): the same signs, the values to float rounding
    vec2 r = ff_lattice_distance(lattice);
    float margin = float(SHELL_SKIP_STEPS) * float(step) * voxel_size_split[0];
    float to_outer = ff_minus(r, outer_radius_split[0], outer_radius_split[1]);
    float to_inner = ff_minus(r, inner_radius_split[0], inner_radius_split[1]);
    bool above = to_outer > margin;
    bool below = to_inner < -margin;
#else
    precise dvec3 p = dvec3(lattice) * voxel_size;
    precise double r = sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
    precise double margin = double(SHELL_SKIP_STEPS) * double(step) * voxel_size;
    bool above = r > outer_radius + margin;
    bool below = r < inner_radius - margin;
    float to_outer = float(r - outer_radius);
    float to_inner = float(r - inner_radius);
#endif
#if EDITS
    // Near an edit's box the edit may have put surface: the noise is needed there as in the band.
    ivec4 info = edit_chunks[chunk];
    bool near_span = info.y > 0 && in_span(offset, info.w);
    if (near_span && (above || below) && near_edits(lattice, info.xy, float(SHELL_SKIP_STEPS * step), above)) {
        above = false;
        below = false;
    }
#endif
    value = above ? to_outer : to_inner;
    return above || below;
#else
    return false;
#endif
}

// The density with the noise: the terrain, then the edits of the chunk that reach the sample.
float noise_density(uint chunk, ivec3 offset, ivec3 lattice) {
    float d = planet_density(lattice);
#if EDITS
    // Outside the span its edits' boxes reach a sample is as if unedited (each loop would pass it by).
    ivec4 info = edit_chunks[chunk];
    if (info.y > 0 && in_span(offset, info.z)) d = apply_edits(lattice, d, info.xy);
#endif
    return d;
}

float chunk_density(uint chunk, ivec3 offset, ivec3 lattice, int step) {
    float value;
    return shell_value(chunk, offset, lattice, step, value) ? value : noise_density(chunk, offset, lattice);
}

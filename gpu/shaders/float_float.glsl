// Float-float arithmetic: a value as hi + lo, two floats (about 48 bits), for the planet-scale
// distances on GPUs without doubles (WebGPU on Metal: gpu/naga_source.py defines NO_F64 there). Built on
// error-free transformations, Knuth's two-sum and Dekker's product, made to survive a compiler that
// treats float arithmetic as real numbers (WebGPU has no `precise`: Mesa, for one, folds s - a with
// s = a + b into b): each rounded result the algorithm relies on passes through hold() (params.glsl),
// an identity the compiler cannot see through, and the product splits its
// factors into 12-bit halves by masking bits, so every partial product is exact, fused or not. fma()
// cannot stand in: without `precise` it may round twice. Every other GPU computes these distances in
// double, as gpu/reference_density.py does; this agrees with it to float32 rounding.

vec2 ff_two_sum(float a, float b) {
    float s = hold(a + b);
    float v = hold(s - a);
    return vec2(s, (a - (s - v)) + (b - v));
}

vec2 ff_quick_sum(float a, float b) {  // |a| >= |b|
    float s = hold(a + b);
    return vec2(s, b - (s - a));
}

vec2 ff_add(vec2 a, vec2 b) {
    vec2 s = ff_two_sum(a.x, b.x);
    vec2 t = ff_two_sum(a.y, b.y);
    s = ff_quick_sum(s.x, s.y + t.x);
    return ff_quick_sum(s.x, s.y + t.y);
}

vec2 ff_halves(float a) {  // a = hi + lo exactly, hi keeping the top 12 of the 24 significant bits
    float hi = uintBitsToFloat(floatBitsToUint(a) & 0xFFFFF000u);
    return vec2(hi, a - hi);
}

vec2 ff_two_product(float a, float b) {  // a * b = x + y exactly
    float p = hold(a * b);
    vec2 x = ff_halves(a), y = ff_halves(b);
    return vec2(p, ((x.x * y.x - p) + x.x * y.y + x.y * y.x) + x.y * y.y);
}

vec2 ff_mul(vec2 a, vec2 b) {
    vec2 p = ff_two_product(a.x, b.x);
    return ff_quick_sum(p.x, p.y + (a.x * b.y + a.y * b.x));
}

vec2 ff_sqrt(vec2 a) {  // a > 0: one Newton step from the float root, on the exact residual
    float s = hold(sqrt(a.x));
    vec2 square = ff_two_product(s, s);
    return ff_quick_sum(s, (((a.x - square.x) - square.y) + a.y) / (2.0 * s));
}

vec2 ff_from_int(int i) {  // exact: each part has at most 24 significant bits
    return ff_two_sum(float(i & ~255), float(i & 255));
}

// One coordinate of lattice * voxel_size (planet units), from the Params block's split voxel size.
vec2 ff_planet_coordinate(int lattice) {
    return ff_mul(ff_from_int(lattice), vec2(voxel_size_split[0], voxel_size_split[1]));
}

// |lattice * voxel_size|.
vec2 ff_lattice_distance(ivec3 lattice) {
    vec2 x = ff_planet_coordinate(lattice.x);
    vec2 y = ff_planet_coordinate(lattice.y);
    vec2 z = ff_planet_coordinate(lattice.z);
    vec2 sum = ff_add(ff_add(ff_mul(x, x), ff_mul(y, y)), ff_mul(z, z));
    return sum.x > 0.0 ? ff_sqrt(sum) : vec2(0.0);
}

// float(a / b), b > 0: the float quotient, corrected by the exact remainder.
float ff_quotient(vec2 a, vec2 b) {
    float q = hold(a.x / b.x);
    vec2 r = ff_add(a, -ff_mul(vec2(q, 0.0), b));
    return q + r.x / b.x;
}

// The local up, (lattice * voxel_size) / |lattice * voxel_size| rounded to float as the reference's
// double quotient is (distance: ff_lattice_distance; 0 at the centre, where any up does).
vec3 ff_up(ivec3 lattice, vec2 distance) {
    if (distance.x <= 0.0) return vec3(0.0);
    return vec3(ff_quotient(ff_planet_coordinate(lattice.x), distance),
                ff_quotient(ff_planet_coordinate(lattice.y), distance),
                ff_quotient(ff_planet_coordinate(lattice.z), distance));
}

// float(distance - radius), the radius one of the block's split pairs.
float ff_minus(vec2 distance, float hi, float lo) {
    vec2 d = ff_add(distance, vec2(-hi, -lo));
    return d.x + d.y;
}

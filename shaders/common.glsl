// Helpers shared by every stage of the GL port (spec §1), written literally as the contract
// states them so that the float order is the reference's. Every stage file is compiled as
// "#version 450 core" + this file + the stage file (src/gl/shaders.cpp); GLSL has no #include.
//
// `precise` (GLSL 4.00) keeps the written order and forbids fusing a*b + c into one fused
// multiply-add (spec §1, float policy); every value that enters a layer is declared precise.

const float kNormalizeEps = 1e-12; // spec §1, safeNormalize
const float kMaxLobeExponent = 16384.0; // spec §3, lobe exponents clamped to [0, 16384]
const float kExp2ZeroBelow = -150.0; // spec §1: exp2 rounds to +0 at or below this

// sat(x) = x > 0 ? (x < 1 ? x : 1) : 0 (spec §1; a NaN input gives 0).
float sat(float x) {
    return x > 0.0 ? (x < 1.0 ? x : 1.0) : 0.0;
}

vec3 sat3(vec3 v) {
    return vec3(sat(v.x), sat(v.y), sat(v.z));
}

// dot(a, b) = (a.x b.x + a.y b.y) + a.z b.z, left to right (spec §1). GLSL's dot() leaves the
// order to the compiler.
float dot3(vec3 a, vec3 b) {
    precise float r = (a.x * b.x + a.y * b.y) + a.z * b.z;
    return r;
}

vec3 cross3(vec3 a, vec3 b) {
    precise vec3 r = vec3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
    return r;
}

// mix(a, b, t) = a + t (b - a) (spec §1 notation; GLSL's mix() is a (1 - t) + b t).
vec3 mix3(vec3 a, vec3 b, float t) {
    precise vec3 r = a + t * (b - a);
    return r;
}

// safeNormalize(v, fb): d = dot(v, v); !(d > 1e-12) -> fb; else v * (1 / sqrt(d)) (spec §1).
// A correctly rounded sqrt and a division, not inversesqrt.
vec3 safeNormalize(vec3 v, vec3 fb) {
    precise float d = dot3(v, v);
    if (!(d > kNormalizeEps)) {
        return fb;
    }
    precise float inv = 1.0 / sqrt(d);
    precise vec3 r = v * inv;
    return r;
}

// powSafe(x, e) (spec §1): x <= 0 (or NaN) -> (e == 0 ? 1 : 0); else exp2(e log2 x), exactly 0
// where e log2 x <= -150.
float powSafe(float x, float e) {
    if (!(x > 0.0)) {
        return e == 0.0 ? 1.0 : 0.0;
    }
    precise float y = e * log2(x);
    if (y <= kExp2ZeroBelow) {
        return 0.0;
    }
    precise float r = exp2(y);
    return r;
}

// Lobe exponent clamp to [0, 16384] (spec §3; NaN -> 0).
float clampLobeExponent(float e) {
    return e > 0.0 ? (e < kMaxLobeExponent ? e : kMaxLobeExponent) : 0.0;
}

// Geometry pass, fragment stage: writes the G-buffer of spec §2 for one covered pixel: albedo
// and sand mask (G0), the final shading normal (G1, spec §8), roughness / metalness / sparkle
// value (G2, spec §9.2), the geometric normal, view depth and mapping coordinate (outputs of
// the EXR). Window depth goes to the DEPTH32F buffer (test LESS, cleared to 1).

in vec3 vPosition;
in vec3 vNormal;
in vec4 vTangent;
in vec2 vUv;

layout(location = 0) out vec4 oAlbedo;  // rgb = linear albedo A, a = sand mask M
layout(location = 1) out vec4 oNormal;  // xyz = shading normal N (0 when none), w = material id
layout(location = 2) out vec4 oSurface; // roughness, metalness, sparkle value P, view depth
layout(location = 3) out vec4 oGeo;     // xyz = geometric normal N_geo, w = 1 (covered)
layout(location = 4) out vec4 oMapping; // xy = mapping coordinate m (metres)

// Texture units of the maps (src/gl/renderer.cpp binds them per draw).
layout(binding = 0) uniform sampler2D uGlitter;
layout(binding = 1) uniform sampler2D uWavy;
layout(binding = 2) uniform sampler2D uSmall;
layout(binding = 3) uniform sampler2D uSparkle;
layout(binding = 4) uniform sampler2D uAlbedoMap;

// Filter of a map's sampler (raster spec §4.9); kNoMap where the material does not use it.
const int kNoMap = -1;
const int kNearest = 0;
const int kBilinear = 1;
const int kTrilinear = 2;
const int kNearestLod0 = 3;

// The parameters of one draw (one mesh, one material).
layout(std140, binding = 0) uniform DrawParams {
    vec4 uAlbedo;    // rgb = material albedo (linear), a = roughness
    vec4 uInvTile;   // 1/S of glitter, wavy, small, sparkle (rounded to float on the host, §9.5)
    vec4 uNormals;   // k_g, k_d, p_s, metalness
    vec4 uMapping;   // x = uvScale, y = 1/uvScale (albedo texture), z = sand mask
    ivec4 uMaps;     // filters of glitter, detail (wavy and small), sparkle, albedo texture
    ivec4 uFlags;    // x = material id, y = mapping (0 worldXZ, 1 meshUV), z = fine derivatives
};

// Spec §9.4: texel (i, j) of level 0 with repeat semantics whatever the wrap mode.
vec4 fetchNearestLod0(sampler2D s, vec2 uv) {
    ivec2 size = textureSize(s, 0);
    precise float fu = uv.x - floor(uv.x);
    precise float fv = uv.y - floor(uv.y);
    precise float xu = fu * float(size.x);
    precise float yv = fv * float(size.y);
    int i = min(int(floor(xu)), size.x - 1);
    int j = min(int(floor(yv)), size.y - 1);
    return texelFetch(s, ivec2(i, j), 0);
}

// A map lookup at (u, v) = m (1/S) with derivatives dm/dx (1/S), dm/dy (1/S) (spec §9.5). The
// sampler object bound to the unit carries wrap, filter, LOD bias and anisotropy (scene keys).
vec4 sampleMap(sampler2D s, int filterMode, vec2 m, vec2 dmdx, vec2 dmdy, float invTile) {
    precise vec2 uv = m * invTile;
    if (filterMode == kNearestLod0) {
        return fetchNearestLod0(s, uv);
    }
    precise vec2 dx = dmdx * invTile;
    precise vec2 dy = dmdy * invTile;
    return textureGrad(s, uv, dx, dy);
}

// Spec §9.1: n = safeNormalize(2c - 1, z) of the filtered UNORM value c.
vec3 decodeNormal(vec3 c) {
    precise vec3 v = 2.0 * c - vec3(1.0);
    return safeNormalize(v, vec3(0.0, 0.0, 1.0));
}

// Spec §8.2: slerp with exact endpoints, nlerp above cos 0.9995, the antipodal rule below
// -0.9999.
vec3 slerpUnit(vec3 a, vec3 b, float tIn) {
    float t = sat(tIn);
    if (t == 0.0) {
        return a;
    }
    if (t == 1.0) {
        return b;
    }
    precise float c = dot3(a, b);
    if (c > 0.9995) {
        return safeNormalize(mix3(a, b, t), a);
    }
    if (c < -0.9999) {
        return t < 0.5 ? a : b;
    }
    precise vec3 axb = cross3(a, b);
    precise float omega = atan(sqrt(dot3(axb, axb)), c);
    precise float s = sin(omega);
    precise vec3 r = (sin((1.0 - t) * omega) * a + sin(t * omega) * b) / s;
    return r;
}

// Spec §8.3: reoriented normal mapping, RNM(base, detail).
vec3 rnm(vec3 base, vec3 detail) {
    precise vec3 t = base + vec3(0.0, 0.0, 1.0);
    if (t.z < 1e-4) {
        return base;
    }
    precise vec3 u = vec3(-detail.x, -detail.y, detail.z);
    precise vec3 v = t * dot3(t, u) / t.z - u;
    return safeNormalize(v, base);
}

// Spec §8.3: the tangent-space normal from the detail maps and the glitter map.
vec3 composeShadingNormal(vec3 nSmall, vec3 nWavy, vec3 nGlitter, float s, float ps, float kd,
                          float kg) {
    const vec3 z = vec3(0.0, 0.0, 1.0);
    vec3 nd = kd == 0.0 ? z : slerpUnit(z, slerpUnit(nSmall, nWavy, powSafe(sat(s), ps)), kd);
    vec3 ng = slerpUnit(z, nGlitter, kg);
    return rnm(nd, ng);
}

// Spec §8.1: n_world = safeNormalize((n_t.x T + n_t.y B) + n_t.z N, N).
vec3 applyTangentFrame(vec3 nt, vec3 T, vec3 B, vec3 N) {
    precise vec3 v = (nt.x * T + nt.y * B) + nt.z * N;
    return safeNormalize(v, N);
}

void main() {
    // Mapping coordinate (spec §9.5) and its quad derivatives (raster spec §4.12), taken in
    // uniform control flow before any branch.
    precise vec2 m = uFlags.y == 0 ? vPosition.xz : vUv * uMapping.x;
    vec2 dmdx = uFlags.z != 0 ? dFdxFine(m) : dFdxCoarse(m);
    vec2 dmdy = uFlags.z != 0 ? dFdyFine(m) : dFdyCoarse(m);

    // Geometric normal; back faces (two-sided materials) see the negated front-face normal.
    bool front = gl_FrontFacing;
    vec3 nInterp = vNormal;
    bool hasNormal = dot3(nInterp, nInterp) > kNormalizeEps;
    vec3 nFront = safeNormalize(nInterp, vec3(0.0, 1.0, 0.0));
    vec3 nGeo = (hasNormal && !front) ? -nFront : nFront;
    vec3 N = hasNormal ? nGeo : vec3(0.0);

    if (hasNormal && (uMaps.x != kNoMap || uMaps.y != kNoMap)) {
        // Spec §8.1: the frame is evaluated from the front-face normal and negated on back
        // faces. worldXZ mapping (or a mesh without a UV frame): the per-pixel world-planar
        // frame in its division-free form; meshUV: the interpolated UV tangent.
        vec3 T;
        vec3 B;
        // The same float order as the reference's worldPlanarFrame (surface/normals.h) and
        // resolvePixel (src/surface/surface.cpp): T = safeNormalize((n.y, -n.x, 0), x),
        // B = cross3(n, T), flipped when dot3(B, (0, -n.z, n.y)) < 0; meshUV with UV tangents:
        // T = safeNormalize(t - n dot3(n, t), x), B = cross3(n, T) w.
        if (uFlags.y == 0 || vTangent.w == 0.0) {
            vec3 tu = vec3(nFront.y, -nFront.x, 0.0);
            T = safeNormalize(tu, vec3(1.0, 0.0, 0.0));
            B = cross3(nFront, T);
            if (dot3(B, vec3(0.0, -nFront.z, nFront.y)) < 0.0) {
                B = -B;
            }
        } else {
            vec3 t = vTangent.xyz;
            precise vec3 gs = t - nFront * dot3(nFront, t);
            T = safeNormalize(gs, vec3(1.0, 0.0, 0.0));
            precise vec3 b = cross3(nFront, T) * (vTangent.w < 0.0 ? -1.0 : 1.0);
            B = b;
        }
        if (!front) {
            T = -T;
            B = -B;
        }
        const vec3 up = vec3(0.0, 0.0, 1.0);
        vec3 nGlitter = up;
        vec3 nWavy = up;
        vec3 nSmall = up;
        if (uMaps.x != kNoMap) {
            nGlitter = decodeNormal(sampleMap(uGlitter, uMaps.x, m, dmdx, dmdy, uInvTile.x).xyz);
        }
        if (uMaps.y != kNoMap) {
            nWavy = decodeNormal(sampleMap(uWavy, uMaps.y, m, dmdx, dmdy, uInvTile.y).xyz);
            nSmall = decodeNormal(sampleMap(uSmall, uMaps.y, m, dmdx, dmdy, uInvTile.z).xyz);
        }
        float steep = sat(nGeo.y); // s = dot(N_geo, up) of the shaded face (spec §8.3)
        vec3 nt = composeShadingNormal(nSmall, nWavy, nGlitter, steep, uNormals.z,
                                       uMaps.y != kNoMap ? uNormals.y : 0.0,
                                       uMaps.x != kNoMap ? uNormals.x : 0.0);
        N = applyTangentFrame(nt, T, B, nGeo);
    }

    vec3 albedo = uAlbedo.rgb;
    if (uMaps.w != kNoMap) {
        albedo = sampleMap(uAlbedoMap, uMaps.w, m, dmdx, dmdy, uMapping.y).rgb;
    }
    float sparkle = 0.0;
    if (uMaps.z != kNoMap) {
        sparkle = sampleMap(uSparkle, uMaps.z, m, dmdx, dmdy, uInvTile.w).r;
    }
    // View depth: clip w = 1 / gl_FragCoord.w (docs/gpu-porting.md, EXR Z channel).
    float viewDepth = gl_FragCoord.w > 0.0 ? 1.0 / gl_FragCoord.w : 0.0;

    oAlbedo = vec4(albedo, uMapping.z);
    oNormal = vec4(N, float(uFlags.x));
    oSurface = vec4(uAlbedo.a, uNormals.w, sparkle, viewDepth);
    oGeo = vec4(nGeo, 1.0);
    oMapping = vec4(m, 0.0, 0.0);
}

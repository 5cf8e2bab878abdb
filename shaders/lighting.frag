// Lighting pass (spec §2): a full-screen pass that reads the G-buffer with texelFetch,
// reconstructs the world position from the window depth, gathers the lights and sums the
// layers of spec §4-§10 in the binding accumulation order. Writes the beauty (alpha 1) and each
// layer into its own RGBA32F target, and the position it used. Pixels nothing covers are
// discarded: their targets keep the clear values (background with alpha 0, zero layers).

layout(location = 0) out vec4 oBeauty;
layout(location = 1) out vec4 oDiffuse;
layout(location = 2) out vec4 oOcean;
layout(location = 3) out vec4 oGlint;
layout(location = 4) out vec4 oSparkle;
layout(location = 5) out vec4 oRim;
layout(location = 6) out vec4 oPosition; // xyz = P_w, w = 1

layout(binding = 0) uniform sampler2D gAlbedo;  // G0
layout(binding = 1) uniform sampler2D gNormal;  // G1 (w = material id, -1 = nothing drawn)
layout(binding = 2) uniform sampler2D gSurface; // G2
layout(binding = 3) uniform sampler2D gDepth;   // DEPTH32F window depth

layout(std140, binding = 1) uniform FrameParams {
    mat4 uInvViewProj; // M of spec §2: the double inverse of proj * view rounded to float
    vec4 uEye;         // xyz = eye (float), w = image width W
    vec4 uForward;     // xyz = forward (float), w = image height H
    vec4 uAmbient;     // rgb = C_amb
    ivec4 uCounts;     // x = lights, y = 1 when window rows run down (GL_UPPER_LEFT), z = 1 when
                       // the roughness plane is kept (else roughness reads as 1, as the reference)
};

// The shading parameters of one material with the frame's layer switches applied (spec §2.1).
struct MaterialShading {
    ivec4 switches; // sand, diffuse on, diffuse model, maskSpecByNdotL
    ivec4 lobes;    // ocean on, glint on, sparkle on, rim on
    vec4 diffuse;   // ys, gain, sigmaMax, -
    vec4 exponents; // e_oc, e_gl, e_sp, p_rim
    vec4 kcOcean;   // k_oc C_oc
    vec4 kcGlint;   // k_gl C_gl
    vec4 kcSparkle; // k_sp C_sp
    vec4 kcRim;     // k_rim C_rim
};
layout(std430, binding = 0) readonly buffer Materials {
    MaterialShading uMaterials[];
};

struct LightData {
    vec4 vector; // xyz = direction towards the light (directional) or position (point)
    vec4 scale;  // rgb = C I (float product on the host), a = falloff (0 inverse square, 1 none)
    vec4 shape;  // x = range (0 = unlimited), y = type (0 directional, 1 point)
};
layout(std430, binding = 1) readonly buffer Lights {
    LightData uLights[];
};

const int kContrast = 0;
const int kLambert = 1;
const int kOrenNayar = 2;
const int kOrenNayarContrast = 3;
const float kFltMin = 1.17549435e-38; // FLT_MIN, spec §4.2

// Spec §2: point-light attenuation in the written order.
float attenuation(LightData l, float dist) {
    precise float d2 = dist * dist;
    float d2f = d2 > 1e-4 ? d2 : 1e-4;
    precise float a = l.scale.a == 0.0 ? 1.0 / d2f : 1.0;
    float range = l.shape.x;
    if (range > 0.0) {
        if (l.scale.a == 0.0) {
            precise float r = dist / range;
            precise float r2 = r * r;
            precise float w = sat(1.0 - r2 * r2);
            a = a * (w * w);
        } else if (dist > range) {
            a = 0.0;
        }
    }
    return a;
}

// Spec §4.1: D = sat(g ((N.x L.x + (ys N.y) L.y) + N.z L.z)).
float diffuseContrast(vec3 N, vec3 L, float ys, float g) {
    precise float d = g * ((N.x * L.x + (ys * N.y) * L.y) + N.z * L.z);
    return sat(d);
}

// Spec §4.2: A and B of the qualitative model, once per pixel.
vec2 orenNayarCoeffs(float sigma) {
    precise float s2 = sigma * sigma;
    precise float A = 1.0 - (0.5 * s2) / (s2 + 0.33);
    precise float B = (0.45 * s2) / (s2 + 0.09);
    return vec2(A, B);
}

// Spec §4.2: cos(phi) from the tangent-plane projections (0 when either is shorter than 1e-4).
float orenNayarCosPhi(vec3 N, vec3 L, vec3 V, float NoL, float NoV) {
    precise vec3 pL = L - NoL * N;
    precise vec3 pV = V - NoV * N;
    precise float lenL = sqrt(dot3(pL, pL));
    precise float lenV = sqrt(dot3(pV, pV));
    if (lenL > 1e-4 && lenV > 1e-4) {
        precise float c = dot3(pL, pV) / (lenL * lenV);
        return c;
    }
    return 0.0;
}

// Spec §4.2: the division-free evaluation with cos(theta_i) = ci.
float orenNayarCore(float ci, float crRaw, float cosPhi, vec2 AB) {
    if (!(ci > 0.0)) {
        return 0.0;
    }
    float cr = crRaw > 0.0 ? crRaw : 0.0;
    precise float si = sqrt(max(0.0, 1.0 - ci * ci));
    precise float sr = sqrt(max(0.0, 1.0 - cr * cr));
    precise float sinA;
    precise float tanB;
    if (ci > cr) {
        sinA = sr;
        tanB = si / max(ci, kFltMin);
    } else {
        sinA = si;
        tanB = sr / max(cr, 1e-4);
    }
    float cosPhiPos = cosPhi > 0.0 ? cosPhi : 0.0;
    precise float f = ci * (AB.x + ((AB.y * cosPhiPos) * sinA) * tanB);
    return f;
}

float evalDiffuse(int model, vec3 N, vec3 L, vec3 V, float NoL, float ys, float g, vec2 AB) {
    if (model == kLambert) {
        return sat(NoL);
    }
    if (model == kOrenNayar) {
        if (!(NoL > 0.0)) {
            return 0.0;
        }
        float NoV = dot3(N, V);
        return orenNayarCore(NoL, NoV, orenNayarCosPhi(N, L, V, NoL, NoV), AB);
    }
    if (model == kOrenNayarContrast) {
        float ci = diffuseContrast(N, L, ys, g);
        if (!(ci > 0.0)) {
            return 0.0;
        }
        float NoV = dot3(N, V);
        return orenNayarCore(ci, NoV, orenNayarCosPhi(N, L, V, NoL, NoV), AB);
    }
    return diffuseContrast(N, L, ys, g);
}

// Spec §5, §7, §10: powSafe(max(c, 0), clamp(e, 0, 16384)).
float lobe(float c, float e) {
    return powSafe(c > 0.0 ? c : 0.0, clampLobeExponent(e));
}

void main() {
    ivec2 pix = ivec2(gl_FragCoord.xy);
    vec4 g1 = texelFetch(gNormal, pix, 0);
    int matId = int(g1.w);
    if (matId < 0) {
        discard; // nothing drawn (spec §2: the background keeps alpha 0)
    }
    vec4 g0 = texelFetch(gAlbedo, pix, 0);
    vec4 g2 = texelFetch(gSurface, pix, 0);
    float depth = texelFetch(gDepth, pix, 0).r;

    // Spec §2: ndc of the pixel centre, py counted bottom-up, then the column chain.
    float W = uEye.w;
    float H = uForward.w;
    int rowUp = uCounts.y != 0 ? int(H) - 1 - pix.y : pix.y;
    precise float nx = (2.0 * (float(pix.x) + 0.5)) / W - 1.0;
    precise float ny = (2.0 * (float(rowUp) + 0.5)) / H - 1.0;
    precise float nz = 2.0 * depth - 1.0;
    precise vec4 h = ((uInvViewProj[0] * nx + uInvViewProj[1] * ny) + uInvViewProj[2] * nz) +
                     uInvViewProj[3];
    precise vec3 P = vec3(h.x / h.w, h.y / h.w, h.z / h.w);
    precise vec3 toEye = uEye.xyz - P;
    vec3 V = safeNormalize(toEye, -uForward.xyz);
    vec3 N = safeNormalize(g1.xyz, vec3(0.0, 1.0, 0.0));
    vec3 A = g0.rgb;
    float roughness = uCounts.z != 0 ? g2.r : 1.0;
    float sparkleP = g2.b;

    MaterialShading ms = uMaterials[matId];
    bool sand = ms.switches.x != 0;
    bool diffuseOn = ms.switches.y != 0;
    int model = ms.switches.z;
    bool maskSpec = ms.switches.w != 0;
    bool oceanOn = ms.lobes.x != 0;
    bool glintOn = ms.lobes.y != 0;
    bool sparkleOn = ms.lobes.z != 0;
    bool rimOn = ms.lobes.w != 0;

    // Spec §2, final combination: total = A C_amb; += rim; per light += diffuse, ocean, glint,
    // sparkle, each as its own vector addition.
    precise vec3 total = A * uAmbient.rgb;
    precise vec3 lDiffuse = vec3(0.0);
    precise vec3 lOcean = vec3(0.0);
    precise vec3 lGlint = vec3(0.0);
    precise vec3 lSparkle = vec3(0.0);
    precise vec3 lRim = vec3(0.0);
    float NoV = 0.0;
    vec2 AB = vec2(1.0, 0.0);
    precise vec3 kcSpP = vec3(0.0);
    if (sand) {
        NoV = dot3(N, V);
        if (rimOn) { // spec §6: once per pixel, no albedo, no light colour
            float F = powSafe(1.0 - sat(NoV), ms.exponents.w);
            lRim = ms.kcRim.rgb * F;
            total += lRim;
        }
        if (diffuseOn && (model == kOrenNayar || model == kOrenNayarContrast)) {
            precise float sigma = roughness * ms.diffuse.z;
            AB = orenNayarCoeffs(sigma);
        }
        kcSpP = ms.kcSparkle.rgb * sparkleP;
    }
    if (sand || diffuseOn) {
        for (int j = 0; j < uCounts.x; ++j) {
            LightData ld = uLights[j];
            vec3 L;
            precise vec3 E;
            if (ld.shape.y == 0.0) {
                L = ld.vector.xyz;
                E = ld.scale.rgb;
                if (E.x == 0.0 && E.y == 0.0 && E.z == 0.0) {
                    continue;
                }
            } else {
                precise vec3 d = ld.vector.xyz - P;
                precise float dist = sqrt(dot3(d, d));
                float att = attenuation(ld, dist);
                E = ld.scale.rgb * att; // spec §2: (C I) a, C I first
                if (!(dist > 0.0) || (E.x == 0.0 && E.y == 0.0 && E.z == 0.0)) {
                    continue;
                }
                precise vec3 Ld = d / dist;
                L = Ld;
            }
            float NoL = dot3(N, L);
            if (!sand) { // spec §2: plain Lambert for M = 0
                if (diffuseOn) {
                    precise vec3 c = E * (A * sat(NoL));
                    lDiffuse += c;
                    total += c;
                }
                continue;
            }
            if (diffuseOn) {
                float D = evalDiffuse(model, N, L, V, NoL, ms.diffuse.x, ms.diffuse.y, AB);
                precise vec3 c = E * (A * D);
                lDiffuse += c;
                total += c;
            }
            bool lit = !maskSpec || NoL > 0.0;
            if (!lit) {
                continue;
            }
            if (oceanOn || glintOn) {
                precise vec3 s = L + V;
                precise float dss = dot3(s, s);
                if (dss > kNormalizeEps) { // spec §3: H exists
                    precise float invLen = 1.0 / sqrt(dss);
                    precise vec3 Hv = s * invLen;
                    float NoH = dot3(N, Hv);
                    if (oceanOn) {
                        precise vec3 c = E * (ms.kcOcean.rgb * lobe(NoH, ms.exponents.x));
                        lOcean += c;
                        total += c;
                    }
                    if (glintOn) {
                        precise vec3 c = E * (ms.kcGlint.rgb * lobe(NoH, ms.exponents.y));
                        lGlint += c;
                        total += c;
                    }
                } else {
                    // No half vector: ocean and glint are 0 (an added zero keeps the order).
                    if (oceanOn) {
                        total += E * (ms.kcOcean.rgb * 0.0);
                    }
                    if (glintOn) {
                        total += E * (ms.kcGlint.rgb * 0.0);
                    }
                }
            }
            if (sparkleOn) { // spec §10: R = -L + (2 (N.L)) N
                precise vec3 R = -L + (2.0 * NoL) * N;
                float VoR = dot3(V, R);
                precise vec3 c = E * (kcSpP * lobe(VoR, ms.exponents.z));
                lSparkle += c;
                total += c;
            }
        }
    }
    oBeauty = vec4(total, 1.0);
    oDiffuse = vec4(lDiffuse, 0.0);
    oOcean = vec4(lOcean, 0.0);
    oGlint = vec4(lGlint, 0.0);
    oSparkle = vec4(lSparkle, 0.0);
    oRim = vec4(lRim, 0.0);
    oPosition = vec4(P, 1.0);
}

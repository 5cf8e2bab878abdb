// Bloom (spec §11): one pass of the separable Gaussian. The horizontal pass blurs the bright
// pass max(c - threshold, 0) of the beauty; the vertical pass blurs its result and multiplies
// by the strength. Taps k = -r..r are summed in that order, image edges clamped; the weights
// (normalised, computed in double and rounded to float once) come from the host.

layout(location = 0) out vec4 oColor;

layout(binding = 0) uniform sampler2D uInput;

layout(std430, binding = 2) readonly buffer BloomKernel {
    float uWeights[]; // w[0..r]
};

uniform int uHorizontal;   // 1: horizontal pass over the bright pass of the input
uniform int uRadius;       // r
uniform float uThreshold;  // bright-pass threshold
uniform float uScale;      // 1 for the horizontal pass, the bloom strength for the vertical

vec3 brightPass(vec3 c) {
    return vec3(c.x > uThreshold ? c.x - uThreshold : 0.0, c.y > uThreshold ? c.y - uThreshold : 0.0,
                c.z > uThreshold ? c.z - uThreshold : 0.0);
}

void main() {
    ivec2 pix = ivec2(gl_FragCoord.xy);
    ivec2 size = textureSize(uInput, 0);
    precise vec3 acc = vec3(0.0);
    for (int k = -uRadius; k <= uRadius; ++k) {
        ivec2 q = uHorizontal != 0 ? ivec2(clamp(pix.x + k, 0, size.x - 1), pix.y)
                                   : ivec2(pix.x, clamp(pix.y + k, 0, size.y - 1));
        vec3 c = texelFetch(uInput, q, 0).rgb;
        if (uHorizontal != 0) {
            c = brightPass(c);
        }
        float w = uWeights[k < 0 ? -k : k];
        acc += w * c;
    }
    precise vec3 o = uScale * acc;
    oColor = vec4(o, 1.0);
}

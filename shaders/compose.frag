// Compose and Copy (spec §11): the accumulation buffer plus bloom, tone map, contrast, hue,
// saturation and colour filter (or Copy's clamp), written as float display values, and their
// sRGB encode (encode8) into a non-sRGB 8-bit target.

layout(location = 0) out vec4 oDisplay; // rgb = display-referred linear value, before encode8
layout(location = 1) out vec4 oSrgb8;   // rgb = encode8(display) / 255 (RGBA8 UNORM target)

layout(binding = 0) uniform sampler2D uBeauty;
layout(binding = 1) uniform sampler2D uBloom;

layout(std140, binding = 2) uniform ComposeParams {
    vec4 uTone;    // exposure Ex, contrast K, hue shift dh, saturation Sat
    vec4 uFilter;  // rgb = F
    ivec4 uModes;  // x = Compose (1) or Copy (0), y = bloom on
};

vec3 rgbToHsv(vec3 c) {
    float mx = max(c.x, max(c.y, c.z));
    float mn = min(c.x, min(c.y, c.z));
    precise float d = mx - mn;
    precise float s = d / (mx + 1e-10);
    precise float h = 0.0;
    if (d > 0.0) {
        if (mx == c.x) {
            h = (c.y - c.z) / d;
        } else if (mx == c.y) {
            h = (c.z - c.x) / d + 2.0;
        } else {
            h = (c.x - c.y) / d + 4.0;
        }
        h = h / 6.0;
        if (h < 0.0) {
            h += 1.0;
        }
        if (h >= 1.0) {
            h = 0.0;
        }
    }
    return vec3(h, s, mx);
}

vec3 hsvToRgb(vec3 hsv) {
    precise float h6 = hsv.x * 6.0;
    float i = floor(h6);
    precise float f = h6 - i;
    float s = hsv.y;
    float v = hsv.z;
    precise float p = v * (1.0 - s);
    precise float q = v * (1.0 - s * f);
    precise float t = v * (1.0 - s * (1.0 - f));
    int sector = int(i) % 6;
    if (sector < 0) {
        sector += 6;
    }
    if (sector == 0) return vec3(v, t, p);
    if (sector == 1) return vec3(q, v, p);
    if (sector == 2) return vec3(p, v, t);
    if (sector == 3) return vec3(p, q, v);
    if (sector == 4) return vec3(t, p, v);
    return vec3(v, p, q);
}

float oetf(float x) {
    float c = sat(x);
    return c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1.0 / 2.4) - 0.055;
}

// encode8: floor(255 y + 0.5) (NaN -> 0), as the UNORM value code / 255.
float encode8(float x) {
    float y = oetf(x);
    float code = floor(255.0 * y + 0.5);
    return code > 0.0 ? code / 255.0 : 0.0;
}

void main() {
    ivec2 pix = ivec2(gl_FragCoord.xy);
    precise vec3 c = texelFetch(uBeauty, pix, 0).rgb;
    if (uModes.y != 0) {
        c = c + texelFetch(uBloom, pix, 0).rgb;
    }
    vec3 o;
    if (uModes.x != 0) {
        float ex = uTone.x;
        precise vec3 c1 = vec3(1.0 - exp(-(ex * c.x)), 1.0 - exp(-(ex * c.y)), 1.0 - exp(-(ex * c.z)));
        precise vec3 c2 = sat3((c1 - 0.5) * uTone.y + 0.5);
        vec3 hsv = rgbToHsv(c2);
        precise float x = hsv.x + uTone.z + 1.0;
        hsv.x = x - floor(x);
        vec3 c3 = hsvToRgb(hsv);
        precise float Y = (0.2126 * c3.x + 0.7152 * c3.y) + 0.0722 * c3.z;
        precise vec3 c4 = sat3((c3 - Y) * uTone.w + Y);
        precise vec3 c5 = c4 * uFilter.rgb;
        o = c5;
    } else {
        o = sat3(c);
    }
    oDisplay = vec4(o, 1.0);
    oSrgb8 = vec4(encode8(o.x), encode8(o.y), encode8(o.z), 1.0);
}

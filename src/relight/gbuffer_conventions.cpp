// Depth and normal conventions of stored G-buffers (gbuffer_conventions.h, docs/relight.md).
#include "sandref/relight/gbuffer_conventions.h"

#include <cmath>

#include "sandref/core/error.h"

namespace sandref::relight {

namespace {

template <typename E, std::size_t N>
E fromName(std::string_view n, const std::array<E, N>& all, const char* what) {
    for (const E e : all) {
        if (name(e) == n) {
            return e;
        }
    }
    throw InputError(std::string(what) + ": unknown value '" + std::string(n) + "'");
}

template <typename E, std::size_t N>
std::vector<std::string> names(const std::array<E, N>& all) {
    std::vector<std::string> out;
    for (const E e : all) {
        out.emplace_back(name(e));
    }
    return out;
}

double signNotZero(double v) noexcept {
    return v >= 0.0 ? 1.0 : -1.0;
}

} // namespace

std::string_view name(DepthConvention c) noexcept {
    switch (c) {
    case DepthConvention::Window: return "window";
    case DepthConvention::Window01: return "window01";
    case DepthConvention::Reversed: return "reversed";
    case DepthConvention::ReversedInfinite: return "reversed-infinite";
    case DepthConvention::View: return "view";
    case DepthConvention::Ndc: return "ndc";
    }
    return "window";
}

std::string_view name(NormalEncoding e) noexcept {
    switch (e) {
    case NormalEncoding::Signed: return "signed";
    case NormalEncoding::Unorm: return "unorm";
    case NormalEncoding::Octahedral: return "octahedral";
    case NormalEncoding::OctahedralUnorm: return "octahedral-unorm";
    }
    return "signed";
}

DepthConvention depthConvention(std::string_view n) {
    return fromName(n, kDepthConventions, "--depth");
}

NormalEncoding normalEncoding(std::string_view n) {
    return fromName(n, kNormalEncodings, "--normal-encoding");
}

std::vector<std::string> depthConventionNames() {
    return names(kDepthConventions);
}

std::vector<std::string> normalEncodingNames() {
    return names(kNormalEncodings);
}

bool depthCovered(DepthConvention c, float d) noexcept {
    if (!std::isfinite(d)) {
        return false;
    }
    switch (c) {
    case DepthConvention::Window:
    case DepthConvention::Window01:
    case DepthConvention::Ndc: return d < 1.0f;
    case DepthConvention::Reversed:
    case DepthConvention::ReversedInfinite:
    case DepthConvention::View: return d > 0.0f;
    }
    return false;
}

double viewDepth(DepthConvention c, double d, double n, double f) noexcept {
    switch (c) {
    case DepthConvention::Window: return 2.0 * n * f / ((f + n) - (2.0 * d - 1.0) * (f - n));
    case DepthConvention::Ndc: return 2.0 * n * f / ((f + n) - d * (f - n));
    case DepthConvention::Window01: return n * f / (f - d * (f - n));
    case DepthConvention::Reversed: return n * f / (n + d * (f - n));
    case DepthConvention::ReversedInfinite: return n / d;
    case DepthConvention::View: return d;
    }
    return d;
}

DVec3 pointAtViewDepth(const CameraSetup& cam, int x, int y, double Z) noexcept {
    // The clip-space point (w = Z) of the pixel centre at view depth Z: x_ndc and y_ndc as the
    // reconstruction forms them (row counted bottom-up), z_clip = P[3][2] - P[2][2] Z by the
    // projection (perspectiveRH_NO: z_clip = P[2][2] z_view + P[3][2], z_view = -Z). Keeping
    // w = Z avoids the tiny h.w of far points in NDC form.
    const double W = cam.width, H = cam.height;
    const double nx = 2.0 * (x + 0.5) / W - 1.0;
    const double ny = 2.0 * ((cam.height - 1 - y) + 0.5) / H - 1.0;
    const DVec4 clip{nx * Z, ny * Z, cam.proj[3][2] - cam.proj[2][2] * Z, Z};
    const DVec4 h = cam.invViewProj * clip;
    return DVec3(h) / h.w;
}

double viewDepthOf(const CameraSetup& cam, const DVec3& P) noexcept {
    return -(cam.view * DVec4(P, 1.0)).z;
}

Vec3 decodeNormal(NormalEncoding e, float a, float b, float c) noexcept {
    switch (e) {
    case NormalEncoding::Signed: return {a, b, c};
    case NormalEncoding::Unorm: return {2.0f * a - 1.0f, 2.0f * b - 1.0f, 2.0f * c - 1.0f};
    case NormalEncoding::Octahedral:
    case NormalEncoding::OctahedralUnorm: break;
    }
    double u = static_cast<double>(a), v = static_cast<double>(b);
    if (e == NormalEncoding::OctahedralUnorm) {
        u = 2.0 * u - 1.0;
        v = 2.0 * v - 1.0;
    }
    // The octahedron |x| + |y| + |z| = 1 unfolded onto the square: the upper half (z >= 0) is
    // the inner diamond, the lower half the folded corners.
    double x = u, y = v;
    const double z = (1.0 - std::abs(u)) - std::abs(v);
    if (z < 0.0) {
        x = (1.0 - std::abs(v)) * signNotZero(u);
        y = (1.0 - std::abs(u)) * signNotZero(v);
    }
    const double len = std::sqrt((x * x + y * y) + z * z);
    if (!(len > 0.0)) {
        return Vec3{0.0f}; // NaN input: the lighting pass's bad-normal fallback
    }
    return Vec3(DVec3{x / len, y / len, z / len});
}

} // namespace sandref::relight

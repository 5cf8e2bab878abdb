// The per-pixel inputs of the lighting pass (spec §2): the reconstructed world position and the
// light scale E of each light, checked bit for bit against the contract's formulas evaluated
// step by step in float here.
#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

#include <catch2/catch.hpp>

#include "sandref/passes/camera.h"
#include "sandref/passes/detail/lighting_internal.h"
#include "sandref/passes/lighting.h"
#include "sandref/scene/scene.h"

using namespace sandref;

namespace {

std::uint32_t bits(float f) {
    return std::bit_cast<std::uint32_t>(f);
}

bool sameBits(const Vec3& a, const Vec3& b) {
    return bits(a.x) == bits(b.x) && bits(a.y) == bits(b.y) && bits(a.z) == bits(b.z);
}

// A camera off every axis, so that no matrix element is a round number.
CameraSetup obliqueCamera() {
    Camera c;
    c.eye = DVec3{3.7, 2.15, 9.3};
    c.target = DVec3{-1.2, 0.4, -2.9};
    c.fovYDeg = 41.0;
    c.near = 0.1;
    c.far = 1000.0;
    return makeCameraSetup(c, 320, 180);
}

struct Ndc {
    float x, y, z;
};

// Spec §2, operation by operation: px left to right, py = H - 1 - y bottom-up,
// ndc = (2 (p + 0.5)) / size - 1, ndc.z = 2 d - 1.
Ndc contractNdc(const CameraSetup& cam, int x, int y, float depth) {
    const float W = static_cast<float>(cam.width);
    const float H = static_cast<float>(cam.height);
    const float px = static_cast<float>(x);
    const float py = static_cast<float>(cam.height - 1 - y);
    const float sx = px + 0.5f;
    const float tx = 2.0f * sx;
    const float qx = tx / W;
    const float sy = py + 0.5f;
    const float ty = 2.0f * sy;
    const float qy = ty / H;
    const float dz = 2.0f * depth;
    return Ndc{qx - 1.0f, qy - 1.0f, dz - 1.0f};
}

// Spec §2: h = ((M[0] ndc.x + M[1] ndc.y) + M[2] ndc.z) + M[3], then P = h.xyz / h.w.
Vec3 contractPosition(const CameraSetup& cam, const Ndc& n) {
    const Mat4 M = inverseViewProj<float>(cam);
    float h[4];
    for (int c = 0; c < 4; ++c) {
        const float a = M[0][c] * n.x;
        const float b = M[1][c] * n.y;
        const float ab = a + b;
        const float z = M[2][c] * n.z;
        const float abz = ab + z;
        h[c] = abz + M[3][c];
    }
    return Vec3{h[0] / h[3], h[1] / h[3], h[2] / h[3]};
}

// What GLM's mat4 * vec4 gives: the products added pairwise, (M0 x + M1 y) + (M2 z + M3).
Vec3 pairwisePosition(const CameraSetup& cam, const Ndc& n) {
    const Vec4 h = inverseViewProj<float>(cam) * Vec4{n.x, n.y, n.z, 1.0f};
    return Vec3{h.x / h.w, h.y / h.w, h.z / h.w};
}

Light pointLight(const Vec3& position, const Vec3& color, float intensity, float range) {
    Light l;
    l.type = LightType::Point;
    l.position = position;
    l.color = color;
    l.intensity = intensity;
    l.falloff = Falloff::InverseSquare;
    l.range = range;
    return l;
}

} // namespace

TEST_CASE("reconstructPosition: bit for bit the spec §2 chain", "[lighting][position]") {
    const CameraSetup cam = obliqueCamera();
    const int pixels[][2] = {{0, 0}, {319, 179}, {17, 101}, {160, 90}, {251, 33}, {88, 150}};
    const float depths[] = {0.0f, 0.25f, 0.9731f, 0.99952f, 0.9999871f};
    int cases = 0, pairwiseDiffers = 0, topDownDiffers = 0;
    for (const auto& [x, y] : pixels) {
        for (const float d : depths) {
            const Ndc n = contractNdc(cam, x, y, d);
            const Vec3 want = contractPosition(cam, n);
            const Vec3 got = reconstructPosition(cam, x, y, d);
            INFO("pixel (" << x << ", " << y << "), depth " << d);
            CHECK(sameBits(got, want));
            ++cases;
            if (!sameBits(pairwisePosition(cam, n), want)) {
                ++pairwiseDiffers;
            }
            // The top-down form 1 - (2 (y + 0.5)) / H rounds differently from the contract's.
            const float topDown =
                1.0f - (2.0f * (static_cast<float>(y) + 0.5f)) / static_cast<float>(cam.height);
            if (bits(topDown) != bits(n.y)) {
                ++topDownDiffers;
            }
        }
    }
    CHECK(cases == 30);
    // The summation order and the ndc.y form both change bits: the check above can fail.
    CHECK(pairwiseDiffers > 0);
    CHECK(topDownDiffers > 0);
}

TEST_CASE("reconstructPosition: the centre pixel of an odd image lies on the view axis",
          "[lighting][position]") {
    Camera c;
    c.eye = DVec3{0.0, 10.0, 0.0};
    c.target = DVec3{0.0};
    c.up = DVec3{0.0, 0.0, -1.0};
    const CameraSetup cam = makeCameraSetup(c, 33, 33);
    // ndc = (0, 0, -1): the near plane, 0.1 m below the eye.
    const Vec3 P = reconstructPosition(cam, 16, 16, 0.0f);
    CHECK(P.x == Approx(0.0f).margin(1e-6f));
    CHECK(P.z == Approx(0.0f).margin(1e-6f));
    CHECK(P.y == Approx(9.9f).epsilon(1e-6f));
}

TEST_CASE("gatherLights: point light E = (C I) a(dist), bit for bit", "[lighting][lights]") {
    Scene scene;
    scene.lights = {
        pointLight({3.0f, 1.5f, 5.0f}, {1.0f, 0.6f, 0.3f}, 40.0f, 20.0f),
        pointLight({-7.3f, 2.9f, 0.41f}, {0.37f, 0.81f, 0.93f}, 123.7f, 0.0f),
        pointLight({0.2f, 0.7f, -1.9f}, {0.9f, 0.13f, 0.77f}, 3.3f, 4.5f),
        pointLight({11.0f, 6.1f, 2.2f}, {0.71f, 0.71f, 0.29f}, 977.0f, 0.0f),
    };
    const Vec3 points[] = {
        {0.0f, 0.0f, 0.0f}, {1.37f, 0.113f, 2.71f}, {-2.5f, 0.9f, -0.33f}, {0.61f, -0.07f, 4.4f}};
    int reaching = 0, otherOrderDiffers = 0;
    for (const Vec3& P : points) {
        std::vector<LightSample<float>> out(scene.lights.size());
        std::uint64_t skipped = 0;
        const std::size_t n = gatherLights(scene, P, out.data(), skipped);
        std::size_t k = 0;
        for (const Light& light : scene.lights) {
            // Spec §2: delta, dist = sqrt((dx dx + dy dy) + dz dz), L = delta / dist.
            const float dx = light.position.x - P.x;
            const float dy = light.position.y - P.y;
            const float dz = light.position.z - P.z;
            const float xx = dx * dx, yy = dy * dy, zz = dz * dz;
            const float dist = std::sqrt((xx + yy) + zz);
            // a(dist), inverse square with the 1 cm floor and the range window.
            const float d2 = dist * dist;
            float a = 1.0f / (d2 > 1e-4f ? d2 : 1e-4f);
            if (light.range > 0.0f) {
                const float r = dist / light.range;
                const float r2 = r * r;
                const float t = 1.0f - r2 * r2;
                const float w = t > 0.0f ? (t < 1.0f ? t : 1.0f) : 0.0f;
                a = a * (w * w);
            }
            const float CI[3] = {light.color.x * light.intensity, light.color.y * light.intensity,
                                 light.color.z * light.intensity};
            const Vec3 E{CI[0] * a, CI[1] * a, CI[2] * a};
            if (E.x == 0.0f && E.y == 0.0f && E.z == 0.0f) {
                continue; // beyond the range: skipped
            }
            REQUIRE(k < n);
            INFO("point (" << P.x << ", " << P.y << ", " << P.z << "), light at "
                           << light.position.x);
            CHECK(sameBits(out[k].E, E));
            CHECK(sameBits(out[k].L, Vec3{dx / dist, dy / dist, dz / dist}));
            const float Ia = light.intensity * a;
            const Vec3 other{light.color.x * Ia, light.color.y * Ia, light.color.z * Ia};
            if (!sameBits(other, E)) {
                ++otherOrderDiffers;
            }
            ++k;
            ++reaching;
        }
        CHECK(k == n);
        CHECK(skipped == scene.lights.size() - n);
    }
    CHECK(reaching >= 12);
    // C (I a) rounds differently from (C I) a for some of these: the bit check can fail.
    CHECK(otherOrderDiffers > 0);
}

TEST_CASE("gatherLights: directional light E = C I and its direction as given",
          "[lighting][lights]") {
    Scene scene;
    Light sun;
    sun.direction = Vec3{0.0f, 0.4226183f, -0.9063078f};
    sun.color = Vec3{1.0f, 0.92f, 0.8f};
    sun.intensity = 2.5f;
    scene.lights = {sun};
    std::vector<LightSample<float>> out(1);
    std::uint64_t skipped = 0;
    REQUIRE(gatherLights(scene, Vec3{1.0f, 2.0f, 3.0f}, out.data(), skipped) == 1u);
    CHECK(skipped == 0u);
    CHECK(sameBits(out[0].E, Vec3{1.0f * 2.5f, 0.92f * 2.5f, 0.8f * 2.5f}));
    CHECK(sameBits(out[0].L, sun.direction));
}

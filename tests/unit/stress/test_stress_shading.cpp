// Stress tests of the lighting path: grazing view and grazing light, every lobe and diffuse
// parameter at the bounds the scene loader accepts, flat detail maps, point lights sitting on
// the surface and with range 0. Frames must stay finite, non-negative and deterministic.
#include <cmath>
#include <limits>
#include <numbers>

#include <catch2/catch.hpp>

#include "sandref/passes/detail/lighting_internal.h"
#include "sandref/passes/lighting.h"
#include "sandref/shading/detail/shade_pixel.h"
#include "stress_util.h"

using namespace sandref;
using namespace sandref::stress;

namespace {

// A 2 km x 2 km ground quad at y = 0 (normals up) split into a grid of n x n cells, so the
// lighting sees many distinct positions.
Soup groundGrid(int n, float half) {
    Soup s;
    const Vec3 up{0.0f, 1.0f, 0.0f};
    const float step = 2.0f * half / static_cast<float>(n);
    for (int j = 0; j < n; ++j) {
        for (int i = 0; i < n; ++i) {
            const float x0 = -half + step * static_cast<float>(i), x1 = x0 + step;
            const float z0 = -half + step * static_cast<float>(j), z1 = z0 + step;
            // Counter-clockwise seen from above.
            s.triangle({x0, 0, z0}, {x0, 0, z1}, {x1, 0, z1}, up);
            s.triangle({x0, 0, z0}, {x1, 0, z1}, {x1, 0, z0}, up);
        }
    }
    return s;
}

// The camera 1 mm above the ground looking at the horizon: the view grazes the surface.
Scene grazingScene() {
    Scene s = baseScene();
    s.camera.eye = DVec3{0.0, 1e-3, 0.0};
    s.camera.target = DVec3{0.0, 0.0, -100.0};
    s.camera.near = 1e-4; // the ground below the eye is nearer than 0.1 m in every lower row
    s.lights.clear();
    Light l;
    l.direction = Vec3{1.0f, 0.0f, 0.0f}; // in the surface plane: N.L = 0 exactly
    s.lights.push_back(l);
    l.direction = Vec3{0.0f, 0.0f, -1.0f}; // in the plane, facing away from V: L + V ~ 0
    s.lights.push_back(l);
    l.direction = Vec3{0.0f, 0.0f, 1.0f}; // in the plane, towards the camera: L ~ V
    s.lights.push_back(l);
    l.direction = Vec3{0.0f, -1.0f, 0.0f}; // from below
    s.lights.push_back(l);
    return s;
}

// Every lobe and diffuse parameter of `m` set to its lower or upper bound of the scene loader.
void setBounds(Material& m, bool high, DiffuseModel model, bool mask) {
    ShadingParams& p = m.shading;
    p.diffuse.model = model;
    p.diffuse.ys = high ? 1.0f : 0.0f;
    p.diffuse.gain = high ? 16.0f : 0.0f;
    p.diffuse.sigmaMax = high ? std::numbers::pi_v<float> / 2.0f : 0.0f;
    p.glint.exponent = high ? 16384.0f : 0.0f;
    p.glint.strength = 100.0f;
    p.ocean.exponent = high ? 1024.0f : 0.0f;
    p.ocean.strength = 10.0f;
    p.sparkle.exponent = high ? 4096.0f : 0.0f;
    p.sparkle.strength = 100.0f;
    p.rim.power = high ? 64.0f : 0.0f;
    p.rim.strength = 10.0f;
    p.maskSpecByNdotL = mask;
    m.roughness = high ? 1.0f : 0.0f;
    m.glitter.map.sigma = high ? 1.0f : 0.02f;
    m.sparkleMap.map.density = 0.05f;
    m.sparkleMap.map.radius = 4.0f;
}

// A point light at the loader's largest intensity (1e6 W/sr).
Light pointLight(const Vec3& at, Falloff falloff, float range) {
    Light l;
    l.type = LightType::Point;
    l.position = at;
    l.intensity = 1e6f;
    l.falloff = falloff;
    l.range = range;
    return l;
}

} // namespace

TEST_CASE("stress: grazing view and grazing light with parameters at their bounds",
          "[stress][shading]") {
    const Geometry geo = makeGeometry(groundGrid(4, 1000.0f), false);
    for (const DiffuseModel model : {DiffuseModel::Contrast, DiffuseModel::Lambert,
                                     DiffuseModel::OrenNayar, DiffuseModel::OrenNayarContrast}) {
        for (const bool high : {false, true}) {
            for (const bool mask : {false, true}) {
                CAPTURE(static_cast<int>(model), high, mask);
                Scene scene = grazingScene();
                setBounds(scene.materials[0], high, model, mask);
                const Frame f = renderChecked(scene, geo);
                CHECK(f.stats.raster.clipped > 0u); // the ground passes under the eye
                CHECK(f.stats.pixelsShaded > 0u);
                // Every light reaches every pixel; a tile whose normals all face away from a
                // light skips it whole (culled per tile), never a pixel alone.
                CHECK(f.stats.lightEvaluations + f.stats.lightsSkipped ==
                      4u * f.stats.pixelsShaded);
                CHECK((f.stats.lightsSkipped > 0u) == (f.stats.tileLightsCulled > 0u));
                CHECK(f.stats.badNormals == 0u);
            }
        }
    }
}

TEST_CASE("stress: zero strengths at the upper exponents leave exactly the ambient term",
          "[stress][shading]") {
    // Upper exponents with zero strengths, no rim and diffuse off: every light term must be
    // exactly 0, so the beauty is exactly albedo times ambient.
    const Geometry geo = makeGeometry(groundGrid(2, 1000.0f), false);
    Scene scene = grazingScene();
    Material& m = scene.materials[0];
    setBounds(m, true, DiffuseModel::OrenNayar, false);
    m.shading.glint.strength = 0.0f;
    m.shading.ocean.strength = 0.0f;
    m.shading.sparkle.strength = 0.0f;
    m.shading.rim.strength = 0.0f;
    m.shading.diffuse.enabled = false;
    const Frame f = renderChecked(scene, geo);
    REQUIRE(f.stats.pixelsShaded > 0u);
    std::size_t exact = 0, covered = 0;
    for (std::size_t i = 0; i < f.gbuffer.material.size(); ++i) {
        if (!f.gbuffer.covered(i)) {
            continue;
        }
        ++covered;
        // Albedo times ambient, in float, is what the lighting pass starts from.
        const float expect = m.albedo.x * scene.ambient.x;
        exact += f.layers.beauty[4 * i] == expect ? 1u : 0u;
    }
    CHECK(exact == covered);
}

TEST_CASE("stress: flat detail maps and glitter strength bounds", "[stress][normals]") {
    Soup hill = groundGrid(3, 30.0f);
    for (std::size_t k = 0; k < hill.positions.size(); ++k) {
        Vec3& p = hill.positions[k];
        p.y = 0.2f * std::abs(p.x); // a ridge: slopes of both signs
        hill.normals[k] = glm::normalize(Vec3{p.x > 0.0f ? -0.2f : 0.2f, 1.0f, 0.0f});
    }
    const Geometry geo = makeGeometry(hill, true);
    for (const float glitter : {0.0f, 1.0f}) {
        for (const float steep : {0.1f, 16.0f}) {
            CAPTURE(glitter, steep);
            Scene scene = baseScene();
            scene.camera.eye = DVec3{0.0, 8.0, 20.0};
            scene.camera.target = DVec3{0.0};
            Material& m = scene.materials[0];
            m.detail.enabled = true;
            m.detail.strength = 1.0f;
            m.detail.steepnessPower = steep;
            m.detail.wavy.amplitude = 0.0f; // a flat map: every texel is +z
            m.detail.small.amplitude = 0.0f;
            m.glitter.strength = glitter;
            const Frame f = renderChecked(scene, geo);
            CHECK(f.stats.pixelsShaded > 0u);
            CHECK(f.stats.badNormals == 0u);
            std::size_t unit = 0, covered = 0;
            for (std::size_t i = 0; i < f.gbuffer.material.size(); ++i) {
                if (f.gbuffer.covered(i)) {
                    ++covered;
                    const Vec3 n{f.gbuffer.normal[3 * i], f.gbuffer.normal[3 * i + 1],
                                 f.gbuffer.normal[3 * i + 2]};
                    unit += std::abs(glm::length(n) - 1.0f) < 1e-5f ? 1u : 0u;
                }
            }
            CHECK(unit == covered);
        }
    }
}

TEST_CASE("stress: point lights on the surface, at a vertex and with range 0", "[stress][lights]") {
    // A ground grid seen from above; point lights exactly at a grid vertex, just above the
    // surface, far away, with range 0 (unlimited) and a tiny range, at the loader's maximum
    // intensity, both falloffs.
    const Soup ground = groundGrid(4, 10.0f);
    const Geometry geo = makeGeometry(ground, false);
    Scene scene = baseScene();
    scene.camera.eye = DVec3{0.0, 12.0, 0.5};
    scene.camera.target = DVec3{0.0};
    scene.lights.clear();
    const Vec3 vertex = ground.positions[0];
    for (const Falloff falloff : {Falloff::InverseSquare, Falloff::None}) {
        for (const float range : {0.0f, 1e-30f, 5.0f}) {
            for (const Vec3& at :
                 {vertex, Vec3{0.0f}, Vec3{0.0f, 1e-6f, 0.0f}, Vec3{2.5f, 1e-20f, 0.0f}}) {
                scene.lights.push_back(pointLight(at, falloff, range));
            }
        }
    }
    const Frame f = renderChecked(scene, geo);
    CHECK(f.stats.pixelsShaded == 64u * 48u);
    CHECK(f.stats.lightEvaluations > 0u);
    CHECK(f.stats.lightsSkipped > 0u); // the tiny-range lights reach no pixel centre
}

TEST_CASE("stress: gatherLights at distance 0 and range 0", "[stress][lights]") {
    Scene scene = baseScene();
    scene.lights.clear();
    const Vec3 P{1.5f, -2.0f, 3.25f};
    for (const Falloff falloff : {Falloff::InverseSquare, Falloff::None}) {
        for (const float range : {0.0f, 1.0f}) {
            scene.lights.push_back(pointLight(P, falloff, range));
        }
    }
    Light near = scene.lights[0];
    near.position = P + Vec3{0.0f, 1e-3f, 0.0f}; // 1 mm above: inside the 1 cm floor
    scene.lights.push_back(near);
    std::vector<LightSample<float>> out(scene.lights.size());
    std::uint64_t skipped = 0;
    const std::size_t n = gatherLights(scene, P, out.data(), skipped);
    // A light exactly at P has no direction: it is skipped, whatever its falloff or range.
    CHECK(n == 1u);
    CHECK(skipped == 4u);
    REQUIRE(n == 1u);
    CHECK(out[0].L.x == 0.0f);
    CHECK(out[0].L.y == 1.0f);
    CHECK(out[0].L.z == 0.0f);
    // The 1 cm floor: 1e6 W/sr / 1e-4 m^2 times the default light colour.
    CHECK(out[0].E.x == Approx(1e10f * near.color.x));
    CHECK(std::isfinite(out[0].E.x));
}

TEST_CASE("stress: Oren-Nayar with N.L a denormal and V in the tangent plane",
          "[stress][lighting]") {
    // Light grazing the surface: N.L is the smallest positive float while V lies in the surface
    // plane at right angles to L, so cos(phi) = 0 and cos(theta_r) = 0.
    const Vec3 N{0.0f, 1.0f, 0.0f};
    const Vec3 V{0.0f, 0.0f, 1.0f};
    for (const float tiny :
         {std::numeric_limits<float>::denorm_min(), 1e-39f, std::numeric_limits<float>::min()}) {
        CAPTURE(tiny);
        const Vec3 L{1.0f, tiny, 0.0f}; // unit to float precision
        REQUIRE(dot3(N, L) == tiny);
        const OrenNayarCoeffs<float> c = orenNayarCoeffs(std::numbers::pi_v<float> / 2.0f);
        const float on = orenNayar(N, L, V, c);
        CHECK(std::isfinite(on));
        CHECK(on >= 0.0f);
        CHECK(on <= 1e-30f); // ci * A with cos(phi) = 0: essentially zero
        const float onc = orenNayarContrast(N, L, V, 1.0f, 1.0f, c);
        CHECK(onc == on); // ys = g = 1: the contrast value is N.L itself
        ShadingParams p;
        p.diffuse.model = DiffuseModel::OrenNayar;
        p.diffuse.sigmaMax = std::numbers::pi_v<float> / 2.0f;
        ShadeInput<float> in;
        in.N = N;
        in.V = V;
        const LightSample<float> light{L, Vec3{1.0f}};
        const ShadeResult<float> r =
            shadePixel<float>(in, p, Vec3{0.0f}, std::span<const LightSample<float>>(&light, 1));
        for (int l = 0; l < static_cast<int>(Layer::Count); ++l) {
            CAPTURE(l);
            CHECK(std::isfinite(r.layer[l].x));
            CHECK(r.layer[l].x >= 0.0f);
        }
        CHECK(std::isfinite(r.total.x));
    }
    // At and above the smallest normal number the guard changes nothing: the division-free
    // formula with the unguarded tan(beta).
    const float ci = 1e-3f, cr = 0.0f, cosPhi = 1.0f;
    const OrenNayarCoeffs<float> c = orenNayarCoeffs(1.0f);
    const float si = std::sqrt(1.0f - ci * ci);
    CHECK(orenNayarCore(ci, cr, cosPhi, c) == ci * (c.A + c.B * cosPhi * 1.0f * (si / ci)));
}

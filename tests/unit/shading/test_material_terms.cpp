// MaterialTerms::readsViewOrPosition, the question tile reuse asks (docs/sampling.md, "Tiles that
// do not change"): for every combination of the layers' switches and every diffuse model, its
// answer is whether the shading's result really changes with V, found by shading one pixel under
// one directional light from two view directions.
#include <array>

#include <catch2/catch.hpp>

#include "sandref/shading/common.h"
#include "sandref/shading/detail/shade_pixel.h"

using namespace sandref;

TEST_CASE("MaterialTerms::readsViewOrPosition: true exactly when V changes the result",
          "[lighting][shader][reuse]") {
    ShadeInput<float> in;
    in.albedo = Vec3(0.8f, 0.6f, 0.4f);
    in.roughness = 0.5f;
    in.sparkle = 1.0f;
    // A high and a low sun over a level and a tilted normal: the contrast diffuse saturates
    // under the high sun, so the low one shows Oren-Nayar-contrast's use of V.
    const std::array<Vec3, 2> normals{Vec3(0.0f, 1.0f, 0.0f), normalize(Vec3(0.4f, 0.8f, -0.3f))};
    const std::array<LightSample<float>, 2> suns{
        LightSample<float>{normalize(Vec3(0.3f, 1.0f, 0.2f)), Vec3(2.0f, 1.8f, 1.5f)},
        LightSample<float>{normalize(Vec3(1.0f, 0.25f, 0.3f)), Vec3(2.0f, 1.8f, 1.5f)}};
    const std::array<Vec3, 2> views{normalize(Vec3(0.2f, 1.0f, 0.1f)),
                                    normalize(Vec3(-0.5f, 0.6f, -0.4f))};
    const std::array<DiffuseModel, 4> models{DiffuseModel::Contrast, DiffuseModel::Lambert,
                                             DiffuseModel::OrenNayar,
                                             DiffuseModel::OrenNayarContrast};
    int reads = 0, free = 0;
    for (int bits = 0; bits < 32; ++bits) {
        for (const DiffuseModel model : models) {
            for (const bool sand : {true, false}) {
                ShadingParams p;
                p.sand = sand;
                p.diffuse.enabled = (bits & 1) != 0;
                p.diffuse.model = model;
                p.rim.enabled = (bits & 2) != 0;
                p.ocean.enabled = (bits & 4) != 0;
                p.glint.enabled = (bits & 8) != 0;
                p.sparkle.enabled = (bits & 16) != 0;
                const MaterialTerms<float> m = materialTerms<float>(p);
                bool changes = false; // whether some normal and sun give another result
                for (const Vec3& N : normals) {
                    for (const LightSample<float>& sun : suns) {
                        std::array<Vec3, 2> total;
                        for (std::size_t v = 0; v < 2; ++v) {
                            ShadeInput<float> at = in;
                            at.N = N;
                            at.V = views[v];
                            total[v] =
                                shadePixel<float>(at, m, Vec3(0.1f), std::span(&sun, 1)).total;
                        }
                        changes = changes || total[0] != total[1];
                    }
                }
                INFO("layers " << bits << ", model " << static_cast<int>(model) << ", sand "
                               << sand);
                // A plain (M = 0) pixel is Lambert whatever its switches say (spec §2), so its
                // answer may be true where V changes nothing; a sand pixel's must match.
                if (sand) {
                    CHECK(m.readsViewOrPosition() == changes);
                } else if (!m.readsViewOrPosition()) {
                    CHECK_FALSE(changes);
                }
                (m.readsViewOrPosition() ? reads : free) += 1;
            }
        }
    }
    // Free of V: rim, ocean, glint and sparkle off, and the diffuse off (any of the 4 models)
    // or on with Contrast or Lambert (2), for each mask value.
    CHECK(free == (4 + 2) * 2);
    CHECK(reads == 32 * 4 * 2 - free);
}

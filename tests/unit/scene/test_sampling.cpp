// render.sampling: one switch for every map's sampler (effectiveSampler, scene.h), applied by
// the loader and shown in the resolved scene.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "sandref/scene/scene_loader.h"

using namespace sandref;

namespace {

// A map sampler unlike every value a switch sets, with wrap and quantisation of its own.
SamplerDesc unusual() {
    SamplerDesc s;
    s.wrapU = Wrap::ClampToEdge;
    s.wrapV = Wrap::MirroredRepeat;
    s.filter = Filter::Nearest;
    s.maxAniso = 4;
    s.lodBias = 1.5f;
    s.subTexelBits = 8;
    s.mipFractionBits = 6;
    return s;
}

void checkSampler(const SamplerDesc& s, Filter filter, int maxAniso, float lodBias) {
    CHECK(s.filter == filter);
    CHECK(s.maxAniso == maxAniso);
    CHECK(s.lodBias == lodBias);
    // Not switched: wrap modes and GPU-like quantisation stay the map's own.
    CHECK(s.wrapU == Wrap::ClampToEdge);
    CHECK(s.wrapV == Wrap::MirroredRepeat);
    CHECK(s.subTexelBits == 8);
    CHECK(s.mipFractionBits == 6);
}

} // namespace

TEST_CASE("effectiveSampler: each value sets exactly the documented per-map settings",
          "[scene][sampling]") {
    for (const MapRole role :
         {MapRole::Glitter, MapRole::Sparkle, MapRole::Detail, MapRole::Albedo}) {
        INFO("role " << static_cast<int>(role));
        checkSampler(effectiveSampler(Sampling::PerMap, role, unusual()), Filter::Nearest, 4, 1.5f);
        checkSampler(effectiveSampler(Sampling::NearestLod0, role, unusual()), Filter::NearestLod0,
                     1, 0.0f);
        checkSampler(effectiveSampler(Sampling::Trilinear, role, unusual()), Filter::Trilinear, 1,
                     0.0f);
        // Spec §9.3: the sparkle map is never filtered anisotropically.
        checkSampler(effectiveSampler(Sampling::Aniso16, role, unusual()), Filter::Trilinear,
                     role == MapRole::Sparkle ? 1 : 16, 0.0f);
        checkSampler(effectiveSampler(Sampling::Aniso8, role, unusual()), Filter::Trilinear,
                     role == MapRole::Sparkle ? 1 : 8, 0.0f);
        checkSampler(effectiveSampler(Sampling::Aniso4, role, unusual()), Filter::Trilinear,
                     role == MapRole::Sparkle ? 1 : 4, 0.0f);
        checkSampler(effectiveSampler(Sampling::Aniso2, role, unusual()), Filter::Trilinear,
                     role == MapRole::Sparkle ? 1 : 2, 0.0f);
    }
}

TEST_CASE("render.sampling: the loader switches every map and the resolved scene shows it",
          "[scene][sampling]") {
    const std::string text = R"({ "format": "sandref-scene", "version": 1,
        "render": { "sampling": "aniso16" }, "materials": { "a": {
          "glitter": { "sampler": { "filter": "nearest", "maxAniso": 2, "lodBias": 0.5 } },
          "sparkleMap": { "sampler": { "maxAniso": 8 } },
          "detail": { "sampler": { "filter": "bilinear", "wrapU": "clampToEdge" } } },
        "b": {} }, "meshes": [] })";
    const Scene s = parseScene(text, "sampling.json", {});
    REQUIRE(s.render.sampling == Sampling::Aniso16);
    for (const Material& m : s.materials) {
        INFO("material " << m.name);
        CHECK(m.glitter.sampler.filter == Filter::Trilinear);
        CHECK(m.glitter.sampler.maxAniso == 16);
        CHECK(m.glitter.sampler.lodBias == 0.0f);
        CHECK(m.sparkleMap.sampler.filter == Filter::Trilinear);
        CHECK(m.sparkleMap.sampler.maxAniso == 1);
        CHECK(m.detail.sampler.filter == Filter::Trilinear);
        CHECK(m.detail.sampler.maxAniso == 16);
    }
    CHECK(s.materials[0].detail.sampler.wrapU == Wrap::ClampToEdge); // kept per map
    const auto j = nlohmann::json::parse(s.resolvedJson);
    const auto& g = j.at("materials").at("a").at("glitter").at("sampler");
    CHECK(g.at("filter") == "trilinear");
    CHECK(g.at("maxAniso") == 16);
    CHECK(g.at("lodBias") == 0.0);
    CHECK(j.at("materials").at("a").at("sparkleMap").at("sampler").at("maxAniso") == 1);
    CHECK(j.at("render").at("sampling") == "aniso16");
    // perMap (the default) leaves the samplers as given.
    const Scene p = parseScene(text, "sampling.json", {{"render.sampling", "perMap", ""}});
    CHECK(p.materials[0].glitter.sampler.filter == Filter::Nearest);
    CHECK(p.materials[0].glitter.sampler.maxAniso == 2);
    CHECK(p.materials[0].sparkleMap.sampler.maxAniso == 8);
    CHECK(p.materials[1].sparkleMap.sampler.maxAniso == 1); // spec §9.3 default
    // aniso8 limits the anisotropic maps to 8 probes; the sparkle map stays isotropic.
    const Scene a8 = parseScene(text, "sampling.json", {{"render.sampling", "aniso8", ""}});
    CHECK(a8.materials[0].glitter.sampler.maxAniso == 8);
    CHECK(a8.materials[0].sparkleMap.sampler.maxAniso == 1);
    // A value outside the list is refused, naming the key.
    CHECK_THROWS_WITH(parseScene(text, "sampling.json", {{"render.sampling", "aniso32", ""}}),
                      Catch::Contains("render.sampling"));
}

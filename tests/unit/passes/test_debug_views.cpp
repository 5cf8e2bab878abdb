// The debug views (passes/debug_views.h, docs/debug-views.md) at 160x90: every view is the
// frame's size; a constant channel is one colour; the texture views show the sampler's own
// choice (chooseLevel, which tests/unit/texture checks against the kernels); the texel view
// changes colour exactly where the texel changes; lights-per-tile holds the culling's counts;
// and a frame without views allocates nothing for them and writes the same outputs as one with.
#include <algorithm>
#include <bit>
#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "sandref/core/color_ramp.h"
#include "sandref/core/tiles.h"
#include "sandref/passes/debug_views.h"
#include "sandref/passes/frame.h"
#include "sandref/passes/frame_output.h"
#include "sandref/passes/lighting.h"
#include "sandref/scene/scene_loader.h"
#include "support/scenes.h"

using namespace sandref;

namespace {

constexpr int kW = 160, kH = 90;

// Point lights of small range over the plane (two overlapping, one far off the plane).
constexpr const char* kPointLights = R"([
  { "type": "point", "position": [-2, 0.3, 0], "intensity": 4, "range": 0.8 },
  { "type": "point", "position": [1.5, 0.3, -1.5], "intensity": 4, "range": 0.6 },
  { "type": "point", "position": [2, 0.3, 1.8], "intensity": 4, "range": 1.0 },
  { "type": "point", "position": [-1.5, 0.3, 0.4], "intensity": 4, "range": 0.7 },
  { "type": "point", "position": [30, 0.3, 30], "intensity": 4, "range": 1.0 } ])";

// A 6 m sand plane at 160x90, tiles of 16: seen from above it leaves the sides uncovered;
// `oblique` looks at it from low down, so the glitter map's level of detail varies. The
// glitter map has 256 texels per `glitterTile` metres.
Scene viewScene(const std::string& views, bool oblique = false, double glitterTile = 0.5) {
    test::FlatPlane p;
    p.width = kW;
    p.height = kH;
    p.tileSize = 16;
    p.size = 6.0;
    p.lights = kPointLights;
    if (oblique) {
        p.camera = R"("eye": [0, 1.2, 4], "target": [0, 0, -1], "up": [0, 1, 0])";
        p.fovYDeg = 50.0;
    }
    p.material = R"("albedoLinear": [0.8, 0.6, 0.4], "roughness": 0.37,
        "glitter": { "size": 256, "tile": )" +
                 std::to_string(glitterTile) + R"(,
                     "sampler": { "filter": "trilinear", "maxAniso": 8 } })";
    if (!views.empty()) {
        p.renderExtra = R"(, "debugViews": )" + views;
    }
    return parseScene(test::flatPlaneScene(p), "views.json");
}

// Every view by its name, and one with a map suffix.
std::vector<std::string> allViews() {
    std::vector<std::string> names;
    for (int k = 0; k < static_cast<int>(DebugViewKind::Count); ++k) {
        names.push_back(debugViewName(DebugView{static_cast<DebugViewKind>(k)}));
    }
    names.push_back("mip-level:sparkle");
    return names;
}

std::string jsonList(const std::vector<std::string>& names) {
    std::string s = "[";
    for (const std::string& n : names) {
        s += (s.size() > 1 ? ", \"" : "\"") + n + "\"";
    }
    return s + "]";
}

Rgb8 pixel(const DebugImage& img, std::size_t i) {
    return {img.rgb[3 * i], img.rgb[3 * i + 1], img.rgb[3 * i + 2]};
}

Rgb8 heat(double t) {
    Rgb8 c{};
    heatColor(t, c.data());
    return c;
}

std::string textOf(const DebugImage& img, const std::string& key) {
    for (const PngText& t : img.text) {
        if (t.key == key) {
            return t.value;
        }
    }
    return "(none)";
}

// The glitter lookup of covered pixel i as the resolve formed it: G-buffer coordinate and
// derivatives over the map's tile (surface/resolve_batch.h, lookupBatch).
struct GlitterLookup {
    LevelChoice choice;
    TexelIndex texel;
};
GlitterLookup glitterLookup(const Scene& scene, const PreparedFrame& pf, const GBuffer& gb,
                            std::size_t i) {
    const Material& m = scene.materials[gb.material[i]];
    const Texture& tex = *pf.textures.perMaterial[gb.material[i]].glitter;
    const float inv = 1.0f / m.glitter.map.tile;
    const Vec2 uv(gb.uv[2 * i] * inv, gb.uv[2 * i + 1] * inv);
    const Vec2 dx(gb.duvdx[2 * i] * inv, gb.duvdx[2 * i + 1] * inv);
    const Vec2 dy(gb.duvdy[2 * i] * inv, gb.duvdy[2 * i + 1] * inv);
    GlitterLookup l;
    l.choice = chooseLevel(tex, m.glitter.sampler, dx, dy);
    l.texel = texelAt(tex, m.glitter.sampler, l.choice.level, uv);
    return l;
}

} // namespace

TEST_CASE("debug views: one image per view, the frame's size, background where nothing is drawn",
          "[render][debug-views]") {
    const Scene scene = viewScene(jsonList(allViews()));
    REQUIRE(scene.render.debugViews.size() == allViews().size());
    PreparedFrame pf;
    const Frame f = render(scene, {}, pf);
    std::size_t uncovered = 0;
    for (std::size_t i = 0; i < static_cast<std::size_t>(kW * kH); ++i) {
        uncovered += f.gbuffer.covered(i) ? 0u : 1u;
    }
    REQUIRE(uncovered > 1000); // the sides of the image see no plane
    REQUIRE(uncovered < static_cast<std::size_t>(kW * kH) / 2);
    for (const DebugView& v : scene.render.debugViews) {
        const DebugImage img = makeDebugView(scene, pf, f, v);
        INFO(debugViewName(v));
        CHECK(img.width == kW);
        CHECK(img.height == kH);
        REQUIRE(img.rgb.size() == static_cast<std::size_t>(3 * kW * kH));
        CHECK(textOf(img, "sandref:view") == debugViewName(v));
        if (v.kind == DebugViewKind::LightsPerTile) {
            continue; // its tile grid crosses the background
        }
        std::size_t background = 0;
        for (std::size_t i = 0; i < static_cast<std::size_t>(kW * kH); ++i) {
            if (!f.gbuffer.covered(i)) {
                background += pixel(img, i) == kDebugBackground ? 1u : 0u;
            }
        }
        CHECK(background == uncovered);
    }
}

TEST_CASE("debug views: a constant channel is one colour, the ramp's middle",
          "[render][debug-views]") {
    const Scene scene = viewScene(R"(["roughness", "materialId", "N"])");
    PreparedFrame pf;
    const Frame f = render(scene, {}, pf);
    const DebugImage rough = makeDebugView(scene, pf, f, scene.render.debugViews[0]);
    const DebugImage mat = makeDebugView(scene, pf, f, scene.render.debugViews[1]);
    const DebugImage normal = makeDebugView(scene, pf, f, scene.render.debugViews[2]);
    std::size_t covered = 0, same = 0, palette0 = 0, up = 0;
    for (std::size_t i = 0; i < static_cast<std::size_t>(kW * kH); ++i) {
        if (f.gbuffer.covered(i)) {
            ++covered;
            same += pixel(rough, i) == heat(0.5) ? 1u : 0u;
            palette0 += pixel(mat, i) == levelColor(0, 0.0f) ? 1u : 0u;
            // A flat plane's geometric normal is +Y: 0.5 n + 0.5 rounds to (128, 255, 128).
            up += pixel(normal, i) == Rgb8{128, 255, 128} ? 1u : 0u;
        }
    }
    CHECK(covered > 5000);
    CHECK(same == covered);
    CHECK(palette0 == covered);
    CHECK(up == covered);
    CHECK(textOf(rough, "sandref:rangeLo") == "0.370000005");
    CHECK(textOf(rough, "sandref:rangeHi") == "0.370000005");
}

TEST_CASE("debug views: the channel views are named as the EXR's channel groups",
          "[render][debug-views]") {
    const Scene scene = viewScene("");
    const Frame f = render(scene);
    std::set<std::string> names;
    for (const ExrChannel& c : exrChannels(scene, f)) {
        names.insert(c.name);
        const std::size_t dot = c.name.find('.');
        if (dot != std::string::npos) {
            names.insert(c.name.substr(0, dot));
        }
    }
    for (int k = 0; k < static_cast<int>(DebugViewKind::MipLevel); ++k) {
        const auto kind = static_cast<DebugViewKind>(k);
        const std::string n = debugViewName(DebugView{kind});
        INFO(n);
        if (debugViewLayer(kind) >= 0) { // the layers this material runs are in the EXR
            CHECK(n == layerName(static_cast<Layer>(debugViewLayer(kind))));
        } else {
            CHECK(names.count(n) == 1);
        }
        CHECK(parseDebugView(n) == DebugView{static_cast<DebugViewKind>(k)});
    }
    CHECK(!parseDebugView("glitter-texel:wavy"));
    CHECK(!parseDebugView("mip-level:"));
    CHECK(parseDebugView("mip-level:small") == DebugView{DebugViewKind::MipLevel, DebugMap::Small});
    CHECK(debugViewName(DebugView{DebugViewKind::AnisoProbes, DebugMap::Wavy}) ==
          "aniso-probes:wavy");
}

TEST_CASE("debug views: mip-level, aniso-probes and glitter-texel show the glitter lookup's own "
          "choice",
          "[render][debug-views][lod]") {
    const Scene scene =
        viewScene(R"(["mip-level", "aniso-probes", "glitter-texel"])", /*oblique=*/true);
    PreparedFrame pf;
    const Frame f = render(scene, {}, pf);
    const GBuffer& gb = f.gbuffer;
    const DebugImage mip = makeDebugView(scene, pf, f, scene.render.debugViews[0]);
    const DebugImage probes = makeDebugView(scene, pf, f, scene.render.debugViews[1]);
    const DebugImage texel = makeDebugView(scene, pf, f, scene.render.debugViews[2]);
    std::set<int> levels, counts;
    std::size_t covered = 0, matchMip = 0, matchProbes = 0, matchTexel = 0;
    for (std::size_t i = 0; i < static_cast<std::size_t>(kW * kH); ++i) {
        if (!gb.covered(i)) {
            continue;
        }
        ++covered;
        const GlitterLookup l = glitterLookup(scene, pf, gb, i);
        levels.insert(l.choice.level);
        counts.insert(l.choice.lod.probes);
        matchMip += pixel(mip, i) == levelColor(l.choice.level, l.choice.fraction) ? 1u : 0u;
        matchProbes += pixel(probes, i) == heat((l.choice.lod.probes - 1) / 7.0) ? 1u : 0u;
        matchTexel += pixel(texel, i) == texelColor(l.texel) ? 1u : 0u; // at the level read
    }
    CHECK(covered > 5000);
    CHECK(matchMip == covered);
    CHECK(matchProbes == covered);
    CHECK(matchTexel == covered);
    CHECK(levels.size() >= 3); // the view has something to show
    CHECK(counts.size() >= 3);
    CHECK(textOf(probes, "sandref:maxAniso") == "8");
    CHECK(textOf(mip, "sandref:legend").rfind("0 #4477aa, 1 #ee7733, 2 ", 0) == 0);
}

TEST_CASE("debug views: glitter-texel changes colour exactly where the texel changes",
          "[render][debug-views][texel]") {
    // 40 m per repeat: near the camera a texel spans several pixels, far off less than one.
    const Scene scene = viewScene(R"(["glitter-texel"])", /*oblique=*/true, 40.0);
    PreparedFrame pf;
    const Frame f = render(scene, {}, pf);
    const GBuffer& gb = f.gbuffer;
    const DebugImage img = makeDebugView(scene, pf, f, scene.render.debugViews[0]);
    std::size_t changes = 0, stays = 0, agree = 0, pairs = 0;
    for (int y = 0; y < kH; ++y) {
        for (int x = 0; x + 1 < kW; ++x) {
            const std::size_t a = gb.index(x, y), b = gb.index(x + 1, y);
            if (!gb.covered(a) || !gb.covered(b)) {
                continue;
            }
            const bool sameTexel =
                glitterLookup(scene, pf, gb, a).texel == glitterLookup(scene, pf, gb, b).texel;
            const bool sameColour = pixel(img, a) == pixel(img, b);
            ++pairs;
            agree += sameTexel == sameColour ? 1u : 0u;
            (sameTexel ? stays : changes) += 1;
        }
    }
    CHECK(agree == pairs);
    CHECK(changes > 500); // near the camera several pixels share a texel, far off none do
    CHECK(stays > 500);
}

TEST_CASE("debug views: lights-per-tile holds the per-tile culling's counts",
          "[render][debug-views][lights]") {
    const Scene scene = viewScene(R"(["lights-per-tile"])");
    PreparedFrame pf;
    const Frame f = render(scene, {}, pf);
    const GBuffer& gb = f.gbuffer;
    const CameraSetup& cam = f.camera;
    const std::vector<int> counts = tileLightCounts(scene, pf, f);
    const TileGrid grid(kW, kH, 16);
    REQUIRE(counts.size() == static_cast<std::size_t>(grid.count()));
    const DMat4 inv = glm::inverse(cam.viewProj);
    std::set<int> seen;
    for (int t = 0; t < grid.count(); ++t) {
        const Rect r = grid.rect(t);
        // The culling's rule (docs/performance.md, "Lights culled per tile"), restated: the box
        // of the tile's frustum slice between its nearest and farthest covered depth; a point
        // light is kept unless the box lies beyond its range (1 + 1e-3) + 1e-3 max(|lo|, |hi|, 1).
        float dmin = 1.0f, dmax = 0.0f;
        bool covered = false;
        std::size_t reach[5] = {};
        for (int y = r.y0; y < r.y1; ++y) {
            for (int x = r.x0; x < r.x1; ++x) {
                const std::size_t i = gb.index(x, y);
                if (!gb.covered(i)) {
                    continue;
                }
                covered = true;
                dmin = std::min(dmin, gb.depth[i]);
                dmax = std::max(dmax, gb.depth[i]);
                const Vec3 P = reconstructPosition(cam, x, y, gb.depth[i]);
                for (std::size_t k = 0; k < 5; ++k) {
                    const Light& l = scene.lights[k];
                    reach[k] += glm::length(P - l.position) < l.range ? 1u : 0u;
                }
            }
        }
        INFO("tile " << t);
        if (!covered) {
            CHECK(counts[static_cast<std::size_t>(t)] == -1);
            continue;
        }
        DVec3 lo(1e300), hi(-1e300);
        for (const int cx : {r.x0, r.x1}) {
            for (const int cy : {r.y0, r.y1}) {
                for (const float z : {dmin, dmax}) {
                    const DVec4 h = inv * DVec4{2.0 * cx / kW - 1.0, 1.0 - 2.0 * cy / kH,
                                                2.0 * static_cast<double>(z) - 1.0, 1.0};
                    lo = glm::min(lo, DVec3(h) / h.w);
                    hi = glm::max(hi, DVec3(h) / h.w);
                }
            }
        }
        int kept = 0, reached = 0;
        for (std::size_t k = 0; k < 5; ++k) {
            const Light& l = scene.lights[k];
            const DVec3 p(l.position);
            const double scale = std::max({glm::length(lo), glm::length(hi), 1.0});
            const bool cull = glm::length(p - glm::clamp(p, lo, hi)) >
                              static_cast<double>(l.range) * (1.0 + 1e-3) + 1e-3 * scale;
            kept += cull ? 0 : 1;
            reached += reach[k] > 0 ? 1 : 0;
        }
        CHECK(counts[static_cast<std::size_t>(t)] == kept);
        CHECK(kept >= reached); // the culling never drops a light that reaches a pixel
        seen.insert(kept);
    }
    CHECK(seen.count(0) == 1);
    CHECK(seen.count(1) == 1);
    CHECK(*seen.rbegin() >= 2);
    // The image: each covered pixel inside a tile (off its grid lines) has the tile's colour.
    const DebugImage img = makeDebugView(scene, pf, f, scene.render.debugViews[0]);
    std::size_t inner = 0, match = 0;
    for (int y = 0; y < kH; ++y) {
        for (int x = 0; x < kW; ++x) {
            const std::size_t i = gb.index(x, y);
            if (x % 16 == 0 || y % 16 == 0 || !gb.covered(i)) {
                continue;
            }
            ++inner;
            match +=
                pixel(img, i) == heat(counts[static_cast<std::size_t>(grid.indexAt(x, y))] / 5.0)
                    ? 1u
                    : 0u;
        }
    }
    CHECK(inner > 4000);
    CHECK(match == inner);
    CHECK(textOf(img, "sandref:lights") == "5");
}

TEST_CASE("debug views: without views nothing is kept for them; with them the outputs are the "
          "same bits",
          "[render][debug-views]") {
    test::FlatPlane p;
    p.width = kW;
    p.height = kH;
    p.renderExtra = R"(, "outputs": ["beauty"])";
    const Scene plain = parseScene(test::flatPlaneScene(p), "plain.json");
    CHECK(plain.resolvedJson.find("debugViews") == std::string::npos);
    const FrameNeeds needs = analyseNeeds(plain);
    CHECK(!needs.gbuffer.uv);
    CHECK(!needs.gbuffer.uvDerivatives);
    CHECK(!needs.gbuffer.viewDepth);
    CHECK(!needs.gbuffer.geoNormal);
    CHECK(!needs.positionPlane);
    CHECK(std::none_of(needs.layerPlane.begin(), needs.layerPlane.end(), [](bool b) { return b; }));
    const Frame f0 = render(plain);
    CHECK(f0.gbuffer.duvdx.empty());
    CHECK(f0.layers.position.empty());
    for (const auto& l : f0.layers.layer) {
        CHECK(l.empty());
    }

    p.renderExtra = R"(, "outputs": ["beauty"], "debugViews": )" + jsonList(allViews());
    const Scene viewed = parseScene(test::flatPlaneScene(p), "plain.json");
    const Frame f1 = render(viewed);
    CHECK(!f1.gbuffer.duvdx.empty()); // kept for the views ...
    const std::vector<ExrChannel> c0 = exrChannels(plain, f0), c1 = exrChannels(viewed, f1);
    REQUIRE(c0.size() == 4); // ... but not written: R, G, B, A
    REQUIRE(c1.size() == c0.size());
    std::size_t differ = 0;
    for (std::size_t k = 0; k < c0.size(); ++k) {
        CHECK(c0[k].name == c1[k].name);
        for (std::size_t i = 0; i < static_cast<std::size_t>(kW * kH); ++i) {
            const std::size_t at = i * static_cast<std::size_t>(c0[k].stride);
            differ += std::bit_cast<std::uint32_t>(c0[k].plane[at]) ==
                              std::bit_cast<std::uint32_t>(c1[k].plane[at])
                          ? 0u
                          : 1u;
        }
    }
    CHECK(differ == 0);
    CHECK(f0.srgb8 == f1.srgb8);
}

TEST_CASE("debug views: a supersampled frame shows its pixel-centre view",
          "[render][debug-views][supersample]") {
    // The G-buffer views of 4 samples per pixel are those of one sample at the pixel centre
    // (docs/sampling.md: the G-buffer outputs come from that view).
    const std::string views = R"(["mip-level", "lights-per-tile", "Z"])";
    const Scene one = viewScene(views, /*oblique=*/true);
    Scene four = one;
    four.render.samplesPerPixel = 4;
    PreparedFrame pf1, pf4;
    const Frame f1 = render(one, {}, pf1);
    const Frame f4 = render(four, {}, pf4);
    REQUIRE(f4.stats.viewsRendered == 5);
    for (const DebugView& v : one.render.debugViews) {
        INFO(debugViewName(v));
        CHECK(makeDebugView(one, pf1, f1, v).rgb == makeDebugView(four, pf4, f4, v).rgb);
    }
}

// `sandref probe [SCENE] X Y`: every intermediate value of one pixel, from the rasterizer's
// triangle through the G-buffer inputs and every texture lookup (levels, probes, texels), each
// light's vectors and dot products, each term before and after its parameters, the layers and
// the accumulation, to the Compose steps; the value of every EXR channel at the pixel, and with
// --test those of a GPU frame beside them (docs/probe.md).
#include <charconv>
#include <cstdio>
#include <iostream>
#include <system_error>

#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "gbuffer_options.h"
#include "probe_report.h"
#include "probe_scene.h"
#include "sandref/core/error.h"
#include "sandref/core/parallel.h"
#include "sandref/passes/frame.h"
#include "sandref/passes/frame_output.h"
#include "sandref/passes/lighting.h"
#include "sandref/passes/pixel_frame.h"
#include "sandref/shading/shader.h"
#include "sandref/surface/surface.h"
#include "sandref/texture/sampler_trace.h"

namespace sandref::cli {

namespace {

using nlohmann::ordered_json;

// One texture lookup the resolve makes for a pixel of a material.
struct LookupSite {
    const char* map;
    const Texture* texture;
    SamplerDesc sampler;
    float tile;
};

// The lookups of a pixel of material `m` in the order the resolve makes them: the normal maps
// (only where the pixel has a normal to perturb), then albedo and sparkle.
std::vector<LookupSite> lookupSites(const Material& m, const MaterialTextures& mt, bool hasNormal) {
    std::vector<LookupSite> out;
    if (hasNormal && mt.glitter) {
        out.push_back({"glitter", mt.glitter, m.glitter.sampler, m.glitter.map.tile});
    }
    if (hasNormal && mt.wavy) {
        out.push_back({"wavy", mt.wavy, m.detail.sampler, m.detail.wavy.tile});
        out.push_back({"small", mt.small, m.detail.sampler, m.detail.small.tile});
    }
    if (mt.albedo) {
        out.push_back({"albedo", mt.albedo, m.albedoTexture->sampler, m.uvScale});
    }
    if (mt.sparkle) {
        out.push_back({"sparkle", mt.sparkle, m.sparkleMap.sampler, m.sparkleMap.map.tile});
    }
    return out;
}

// The traces of the lookups, with the resolve's arithmetic: each coordinate and derivative
// times 1 / tile (surface/resolve_batch.h, lookupBatch) in T.
template <typename T>
ordered_json lookupsReport(const std::vector<LookupSite>& sites, Vec2T<T> uv, Vec2T<T> dx,
                           Vec2T<T> dy) {
    ordered_json out = ordered_json::array();
    for (const LookupSite& s : sites) {
        const T inv = T(1) / static_cast<T>(s.tile);
        const LookupTraceT<T> t = traceLookup(*s.texture, s.sampler, uv * inv, dx * inv, dy * inv);
        out.push_back(lookupReport(s.map, *s.texture, s.sampler, s.tile, t));
    }
    return out;
}

// The double pipeline's lookups of pixel (x, y): its quad resolved in double with the mapping
// coordinates and their derivatives kept (the values the double sampler receives).
ordered_json doubleLookups(const ResolveContext& ctx, const PreparedFrame& pf, int x, int y,
                           const std::vector<LookupSite>& sites) {
    GBufferT<double> gb;
    GBufferLayout layout = pf.needs.gbuffer;
    layout.uv = true;
    layout.uvDerivatives = true;
    const int qx = x & ~1, qy = y & ~1;
    const Rect quad{qx, qy, std::min(qx + 2, ctx.scene->render.width),
                    std::min(qy + 2, ctx.scene->render.height)};
    gb.allocate(quad.width(), quad.height(), layout);
    gb.originX = quad.x0;
    gb.originY = quad.y0;
    resolveRect(ctx, quad, gb);
    const std::size_t i = gb.index(x, y);
    const DVec2 uv(gb.uv[2 * i], gb.uv[2 * i + 1]);
    const DVec2 dx(gb.duvdx[2 * i], gb.duvdx[2 * i + 1]);
    const DVec2 dy(gb.duvdy[2 * i], gb.duvdy[2 * i + 1]);
    return lookupsReport(sites, uv, dx, dy);
}

ordered_json lod(const LodInfo& l) {
    return ordered_json{{"rhoMax", l.rhoMax},
                        {"rhoMin", l.rhoMin},
                        {"probes", l.probes},
                        {"lambda", l.lambda},
                        {"majorAxis", vec(l.majorAxis)}};
}

// What the report says about how the pixel was computed (docs/probe.md, "Samples, precision").
ordered_json viewNote(const Scene& scene, const PixelFrame& f) {
    ordered_json v;
    v["samplesPerPixel"] = scene.render.samplesPerPixel;
    v["precision"] = scene.render.precision == Precision::Double ? "double" : "float";
    v["computed"] = f.method;
    if (scene.render.samplesPerPixel > 1 || scene.render.precision == Precision::Double) {
        v["note"] = std::string("channels: the pixel's final values (every sample, ") +
                    (scene.render.precision == Precision::Double ? "double" : "float") +
                    "); gbuffer, lookups and lighting: the pixel-centre view (the view the "
                    "G-buffer channels come from)" +
                    (scene.render.precision == Precision::Double
                         ? "; lookups traced in double, lighting and post traced in float"
                         : "");
    }
    return v;
}

} // namespace

void addProbeOptions(CLI::App& probe, ProbeOptions& po, GBufferImportOptions& gi) {
    // [SCENE] X Y: CLI11 fills positionals in order and would give an optional scene the first
    // coordinate, so two required positionals and an optional third are read and sorted out
    // afterwards (ProbeOptions::position). Two required ones also keep a repeatable option
    // (--set) from taking the coordinates.
    probe
        .add_option("scene-or-x", po.positionals[0],
                    "SCENE, the scene file (JSON; may be left out with --like), else X")
        ->required();
    probe.add_option("x-or-y", po.positionals[1], "X, the pixel column (0 = left), else Y")
        ->required();
    probe.add_option("y", po.positionals[2], "Y, the pixel row (0 = top), after SCENE X");
    probe.add_option("--like", po.like,
                     "Probe as this sandref render was made: its scene, size, sampling, "
                     "precision and overrides from its header (SCENE is then optional)");
    probe.add_option("--test", po.test,
                     "Show this image's values (a GPU frame) beside sandref's, with the "
                     "difference and the spec 12.3 row");
    probe.add_option("--test-map", po.testMap,
                     "Rename --test channels: TEST=REF,... or a JSON file (as sandref diff "
                     "--map; without --gbuffer, --map does the same)");
    probe.add_flag("--json", po.json, "Print JSON instead of text");
    CLI::Option* g =
        probe.add_option("--gbuffer", po.gbuffer,
                         "Probe a pixel of this stored G-buffer (as sandref relight reads it)");
    addImportOptions(probe, gi, g);
    // One value per --set, so that the coordinates after it stay positionals.
    probe.get_option("--set")->allow_extra_args(false);
    // --map is the G-buffer's with --gbuffer, the --test file's (diff's TEST=REF) without.
    CLI::Option* map = probe.get_option("--map");
    map->remove_needs(g);
    map->description("With --gbuffer, read its channels under other names: OURS=THEIRS,... "
                     "(docs/relight.md); without, rename --test channels: TEST=REF,... (as "
                     "sandref diff --map); or a JSON file");
    po.import = &gi;
}

void ProbeOptions::position(SceneOptions& so, int& x, int& y) const {
    const bool scene = !positionals[2].empty();
    if (scene) {
        so.scene = positionals[0];
    }
    const auto coordinate = [](const std::string& s, const char* what) {
        int v = 0;
        const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
        if (ec != std::errc() || end != s.data() + s.size()) {
            throw InputError(std::string("probe: ") + what + ": expected an integer, got '" + s +
                             "'");
        }
        return v;
    };
    x = coordinate(positionals[scene ? 1 : 0], "x");
    y = coordinate(positionals[scene ? 2 : 1], "y");
}

std::string ProbeOptions::testChannelMap() const {
    const std::string map = import != nullptr ? import->map : std::string();
    if (!testMap.empty()) {
        if (gbuffer.empty() && !map.empty()) {
            throw InputError("probe: --map and --test-map both rename the --test channels; "
                             "give one");
        }
        return testMap;
    }
    if (!map.empty() && gbuffer.empty() && test.empty()) {
        throw InputError("probe: --map requires --gbuffer or --test");
    }
    return gbuffer.empty() ? map : std::string();
}

int runProbe(const SceneOptions& so, const ProbeOptions& po, int x, int y) {
    const std::string testMap = po.testChannelMap();
    const ProbeScene ps = loadProbeScene(so, po.like);
    const Scene& scene = ps.scene;
    if (!ps.mismatch.empty()) {
        std::cerr << "sandref: warning: " << so.scene << " differs from " << po.like
                  << "'s sandref:settings at " << ps.mismatch
                  << "; probing the header's settings\n";
    }
    if (x < 0 || y < 0 || x >= scene.render.width || y >= scene.render.height) {
        throw InputError("probe: pixel (" + std::to_string(x) + ", " + std::to_string(y) +
                         ") is outside the " + std::to_string(scene.render.width) + "x" +
                         std::to_string(scene.render.height) + " image");
    }
    const ThreadLimit limit(so.threads); // renderPixel leaves the thread count to us
    ComposeProbe cp;
    cp.x = x;
    cp.y = y;
    // Only what the pixel needs, bit-identical to the full frame (passes/pixel_frame.h).
    const PixelFrame frame = renderPixel(scene, x, y, &cp);
    const PreparedFrame& pf = frame.prepared;
    const std::size_t p =
        static_cast<std::size_t>(y) * static_cast<std::size_t>(scene.render.width) +
        static_cast<std::size_t>(x);
    const bool dbl = scene.render.precision == Precision::Double;

    ordered_json out;
    out["scene"] = scene.file;
    if (!ps.like.empty()) {
        out["like"] = ps.like;
        out["mode"] = ps.mode;
    }
    out["pixel"] = {x, y};
    out["image"] = {scene.render.width, scene.render.height};
    out["view"] = viewNote(scene, frame);
    const std::uint32_t tri = pf.raster.vis.triangle[p];
    PixelChannels pc;
    pc.values = frame.channels;
    if (tri == raster::kNoTriangle) {
        out["covered"] = false;
        out["background"] = vec(scene.render.background);
    } else {
        out["covered"] = true;
        const ResolveContext ctx = pf.resolveContext(scene);
        ResolveTrace rt;
        const QuadDerivatives d = quadDerivatives(ctx, tri, x, y);
        const PixelSurface s = resolvePixel(ctx, tri, x, y, d, &rt);
        const raster::SetupTriangle& st = pf.raster.triangles[tri];
        const Material& mat = scene.materials[s.material];
        pc.sand = mat.shading.sand;
        pc.looseOceanSparkle =
            mat.shading.ocean.exponent > 64.0f || mat.shading.sparkle.exponent > 64.0f;
        ordered_json g;
        g["setupTriangle"] = tri;
        g["sourceTriangle"] = rt.sourceTriangle;
        g["frontFacing"] = rt.frontFacing;
        g["material"] = mat.name;
        g["windowVertices24.8"] =
            ordered_json::array({{st.x[0], st.y[0]}, {st.x[1], st.y[1]}, {st.x[2], st.y[2]}});
        g["weights"] = vec(rt.eval.weights);
        g["depth"] = s.depth;
        g["viewDepth"] = s.viewDepth;
        g["uv"] = vec(s.uv);
        g["duvdx"] = vec(s.duvdx);
        g["duvdy"] = vec(s.duvdy);
        g["derivatives"] = scene.render.derivatives == Derivatives::Coarse ? "coarse" : "fine";
        g["geoNormal"] = vec(s.geoNormal);
        const MaterialTextures& mt = pf.textures.perMaterial[s.material];
        const bool hasNormal = s.normal != Vec3(0.0f);
        if (mt.glitter || mt.wavy) {
            ordered_json n;
            n["T"] = vec(rt.T);
            n["B"] = vec(rt.B);
            n["steepness"] = rt.steepness;
            if (mt.glitter) {
                n["glitter"] = vec(rt.nGlitter);
                n["glitterLod"] = lod(rt.glitterLod);
            }
            if (mt.wavy) {
                n["wavy"] = vec(rt.nWavy);
                n["wavyLod"] = lod(rt.wavyLod);
                n["small"] = vec(rt.nSmall);
                n["smallLod"] = lod(rt.smallLod);
            }
            n["tangentSpace"] = vec(rt.nTangent);
            g["normalMaps"] = n;
        }
        g["shadingNormal"] = vec(s.normal);
        g["albedo"] = vec(s.albedo);
        if (mt.albedo) {
            g["albedoLod"] = lod(rt.albedoLod);
        }
        g["sandMask"] = s.sand;
        g["roughness"] = s.roughness;
        g["metalness"] = s.metalness;
        if (mt.sparkle) {
            g["sparkle"] = s.sparkle;
            g["sparkleLod"] = lod(rt.sparkleLod);
        }
        out["gbuffer"] = g;
        const std::vector<LookupSite> sites = lookupSites(mat, mt, hasNormal);
        out["lookups"] = dbl ? doubleLookups(ctx, pf, x, y, sites)
                             : lookupsReport(sites, s.uv, s.duvdx, s.duvdy);

        // Lighting from the pixel-centre view's G-buffer, exactly as the lighting pass
        // computes it, with the trace on.
        out["lighting"] = lightingReport(makeLightingFrame(scene, pf.needs, pf.camera),
                                         gbufferView(frame.gbuffer), x, y);
    }
    out["post"] = postReport(scene, frame.beauty, frame.display, frame.srgb8, cp);
    ordered_json ch;
    for (const auto& [name, v] : frame.channels) {
        ch[name] = v;
    }
    out["channels"] = ch;
    if (!po.test.empty()) {
        out["comparison"] = channelReport(pc, po.test, testMap, x, y);
    }
    printReport(out, po.json);
    return kExitOk;
}

} // namespace sandref::cli

// `sandref probe SCENE X Y`: every intermediate value of one pixel, from the rasterizer's
// triangle through the G-buffer inputs, each light's vectors and dot products, each term before
// and after its parameters, the layers and the accumulation, to the Compose steps.
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "probe_report.h"
#include "sandref/core/error.h"
#include "sandref/core/parallel.h"
#include "sandref/passes/frame.h"
#include "sandref/passes/frame_output.h"
#include "sandref/passes/lighting.h"
#include "sandref/passes/pixel_frame.h"
#include "sandref/shading/shader.h"
#include "sandref/surface/surface.h"

namespace sandref::cli {

namespace {

using nlohmann::ordered_json;

ordered_json lod(const LodInfo& l) {
    return ordered_json{{"rhoMax", l.rhoMax},
                        {"rhoMin", l.rhoMin},
                        {"probes", l.probes},
                        {"lambda", l.lambda},
                        {"majorAxis", vec(l.majorAxis)}};
}

} // namespace

int runProbe(const SceneOptions& so, int x, int y, bool asJson) {
    const Scene scene = so.load();
    requireOneSample(scene, "sandref probe traces");
    requireFloat(scene, "sandref probe traces");
    if (x < 0 || y < 0 || x >= scene.render.width || y >= scene.render.height) {
        throw InputError("probe: pixel (" + std::to_string(x) + ", " + std::to_string(y) +
                         ") is outside the " + std::to_string(scene.render.width) + "x" +
                         std::to_string(scene.render.height) + " image");
    }
    const ThreadLimit limit(so.threads); // renderPixel leaves the thread count to us
    ComposeProbe cp;
    cp.x = x;
    cp.y = y;
    // Only what the pixel's quad needs, bit-identical to the full frame (passes/pixel_frame.h).
    const PixelFrame frame = renderPixel(scene, x, y, &cp);
    const PreparedFrame& pf = frame.prepared;
    const std::size_t p =
        static_cast<std::size_t>(y) * static_cast<std::size_t>(scene.render.width) +
        static_cast<std::size_t>(x);

    ordered_json out;
    out["scene"] = scene.file;
    out["pixel"] = {x, y};
    out["image"] = {scene.render.width, scene.render.height};
    const std::uint32_t tri = pf.raster.vis.triangle[p];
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
        ordered_json g;
        g["setupTriangle"] = tri;
        g["sourceTriangle"] = rt.sourceTriangle;
        g["frontFacing"] = rt.frontFacing;
        g["material"] = scene.materials[s.material].name;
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

        // Lighting from the frame's G-buffer, exactly as the lighting pass computes it, with the
        // trace on.
        out["lighting"] = lightingReport(makeLightingFrame(scene, pf.needs, pf.camera),
                                         gbufferView(frame.gbuffer), x, y);
    }
    out["post"] = postReport(scene, frame.beauty, frame.display, frame.srgb8, cp);

    printReport(out, asJson);
    return kExitOk;
}

} // namespace sandref::cli

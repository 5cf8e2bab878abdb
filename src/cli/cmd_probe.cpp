// `sandref probe SCENE X Y`: every intermediate value of one pixel, from the rasterizer's
// triangle through the G-buffer inputs, each light's vectors and dot products, each term before
// and after its parameters, the layers and the accumulation, to the Compose steps.
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "cli_common.h"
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

template <int N, typename T>
ordered_json vec(const glm::vec<N, T, glm::defaultp>& v) {
    ordered_json a = ordered_json::array();
    for (int i = 0; i < N; ++i) {
        a.push_back(v[i]);
    }
    return a;
}

ordered_json lod(const LodInfo& l) {
    return ordered_json{{"rhoMax", l.rhoMax},
                        {"rhoMin", l.rhoMin},
                        {"probes", l.probes},
                        {"lambda", l.lambda},
                        {"majorAxis", vec(l.majorAxis)}};
}

// Prints nested JSON as indented "key: value" lines.
void printText(const ordered_json& j, int indent) {
    for (auto it = j.begin(); it != j.end(); ++it) {
        const std::string pad(static_cast<std::size_t>(indent), ' ');
        const std::string key =
            j.is_array() ? "[" + std::to_string(it - j.begin()) + "]" : it.key();
        if (it->is_object() || (it->is_array() && !it->empty() && it->front().is_structured())) {
            std::cout << pad << key << ":\n";
            printText(*it, indent + 2);
        } else {
            std::cout << pad << key << ": " << it->dump() << '\n';
        }
    }
}

} // namespace

int runProbe(const SceneOptions& so, int x, int y, bool asJson) {
    const Scene scene = so.load();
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
        std::vector<LightSample<float>> lights(scene.lights.size());
        ShadeTrace<float> tr;
        const ShadedPixel sp =
            shadeGBufferPixel(scene, pf.needs, pf.camera, frame.gbuffer, x, y, lights, &tr);
        const ShadeResult<float>& r = sp.result;
        ordered_json l;
        l["P"] = vec(sp.P);
        l["V"] = vec(tr.V);
        l["N"] = vec(tr.N);
        l["normalFallback"] = tr.normalFallback;
        l["NoV"] = tr.NoV;
        l["ambient"] = vec(tr.ambient);
        l["rimRaw"] = tr.rimRaw;
        l["rim"] = vec(tr.rim);
        l["lightsReaching"] = sp.lightsReaching;
        l["lightsSkipped"] = sp.lightsSkipped;
        ordered_json la = ordered_json::array();
        for (int k = 0; k < tr.tracedLights; ++k) {
            const LightTerms<float>& t = tr.lights[k];
            la.push_back(ordered_json{{"L", vec(t.L)},
                                      {"E", vec(t.E)},
                                      {"NoL", t.NoL},
                                      {"mask", t.mask},
                                      {"H", vec(t.H)},
                                      {"hValid", t.hValid},
                                      {"NoH", t.NoH},
                                      {"R", vec(t.R)},
                                      {"VoR", t.VoR},
                                      {"diffuseRaw", t.diffuse.raw},
                                      {"diffuse", vec(t.diffuse.contribution)},
                                      {"oceanRaw", t.ocean.raw},
                                      {"oceanWeighted", vec(t.ocean.weighted)},
                                      {"ocean", vec(t.ocean.contribution)},
                                      {"glintRaw", t.glint.raw},
                                      {"glintWeighted", vec(t.glint.weighted)},
                                      {"glint", vec(t.glint.contribution)},
                                      {"sparkleRaw", t.sparkle.raw},
                                      {"sparkleWeighted", vec(t.sparkle.weighted)},
                                      {"sparkle", vec(t.sparkle.contribution)}});
        }
        l["lights"] = la;
        if (tr.lightCount > tr.tracedLights) {
            l["lightsNotListed"] = tr.lightCount - tr.tracedLights;
        }
        ordered_json layers;
        for (int k = 0; k < static_cast<int>(Layer::Count); ++k) {
            layers[layerName(static_cast<Layer>(k))] = vec(r.layer[k]);
        }
        l["layers"] = layers;
        l["total"] = vec(r.total);
        out["lighting"] = l;
    }
    ordered_json c;
    c["accumulation"] = {frame.beauty[0], frame.beauty[1], frame.beauty[2], frame.beauty[3]};
    c["mode"] = scene.render.compose.enabled ? "compose" : "copy";
    if (cp.filled) {
        const ComposeTrace<float>& t = cp.trace;
        c["bloom"] = vec(t.bloom);
        c["inputWithBloom"] = vec(t.c);
        if (scene.render.compose.enabled) {
            c["toneMapped"] = vec(t.c1);
            c["contrast"] = vec(t.c2);
            c["hsv"] = vec(t.hsv);
            c["hueShifted"] = vec(t.c3);
            c["luminance"] = t.Y;
            c["saturated"] = vec(t.c4);
            c["filtered"] = vec(t.c5);
        }
    }
    c["display"] = {frame.display[0], frame.display[1], frame.display[2]};
    c["srgb8"] = {frame.srgb8[0], frame.srgb8[1], frame.srgb8[2]};
    out["post"] = c;

    if (asJson) {
        std::cout << out.dump(2) << '\n';
    } else {
        printText(out, 0);
    }
    return kExitOk;
}

} // namespace sandref::cli

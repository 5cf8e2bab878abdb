// The shared parts of `sandref probe`'s report (probe_report.h).
#include "probe_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "sandref/compare/agreement.h"
#include "sandref/compare/compare.h"
#include "sandref/core/error.h"
#include "sandref/image/exr_pixel.h"
#include "sandref/image/image.h"
#include "sandref/passes/frame_output.h"
#include "sandref/shading/shader.h"
#include "sandref/texture/texture_io.h"

namespace sandref::cli {

using nlohmann::ordered_json;

ordered_json lightingReport(const LightingFrame& lf, const GBufferView& gb, int x, int y) {
    ShadeTrace<float> tr;
    const ShadedPixel sp = shadeGBufferPixel(lf, gb, x, y, &tr);
    const ShadeResult<float>& r = sp.result;
    ordered_json l;
    l["P"] = vec(sp.P);
    l["V"] = vec(tr.V);
    l["N"] = vec(tr.N);
    l["normalFallback"] = tr.normalFallback;
    l["sandMask"] = sp.sand;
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
    return l;
}

ordered_json postReport(const Scene& scene, const std::array<float, 4>& accumulation,
                        const std::array<float, 3>& display,
                        const std::array<std::uint8_t, 3>& srgb8, const ComposeProbe& cp) {
    ordered_json c;
    c["accumulation"] = accumulation;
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
    c["display"] = display;
    c["srgb8"] = srgb8;
    return c;
}

ordered_json postReport(const Scene& scene, const Frame& frame, const ComposeProbe& cp, int x,
                        int y) {
    const std::size_t p =
        static_cast<std::size_t>(y) * static_cast<std::size_t>(frame.layers.width) +
        static_cast<std::size_t>(x);
    const std::array<float, 4> acc = {frame.layers.beauty[4 * p], frame.layers.beauty[4 * p + 1],
                                      frame.layers.beauty[4 * p + 2],
                                      frame.layers.beauty[4 * p + 3]};
    const std::array<float, 3> display = {frame.display[3 * p], frame.display[3 * p + 1],
                                          frame.display[3 * p + 2]};
    const std::array<std::uint8_t, 3> srgb8 = {frame.srgb8[3 * p], frame.srgb8[3 * p + 1],
                                               frame.srgb8[3 * p + 2]};
    return postReport(scene, acc, display, srgb8, cp);
}

namespace {

template <typename T>
ordered_json levelReport(const LevelReadT<T>& l, Filter filter) {
    ordered_json j;
    j["level"] = l.level;
    j["size"] = {l.width, l.height};
    j["texel"] = vec(l.texel);
    if (filter == Filter::Bilinear || filter == Filter::Trilinear) {
        j["fraction"] = vec(l.fraction);
    }
    ordered_json texels = ordered_json::array();
    for (const TexelRead& t : l.texels) {
        texels.push_back(ordered_json{{"i", t.i},
                                      {"j", t.j},
                                      {"index", t.index},
                                      {"stored", t.stored},
                                      {"decoded", vec(t.decoded)},
                                      {"weight", t.weight}});
    }
    j["texels"] = texels;
    j["value"] = vec(l.value);
    return j;
}

} // namespace

template <typename T>
ordered_json lookupReport(const std::string& map, const Texture& tex, const SamplerDesc& s,
                          float tile, const LookupTraceT<T>& t) {
    ordered_json j;
    j["map"] = map;
    j["texture"] = tex.name;
    j["format"] = texelFormatName(tex.format);
    j["colorSpace"] = colorSpaceName(tex.colorSpace);
    j["levels"] = tex.levels.size();
    j["sampler"] = ordered_json{
        {"filter", filterName(s.filter)}, {"wrap", {wrapName(s.wrapU), wrapName(s.wrapV)}},
        {"maxAniso", s.maxAniso},         {"lodBias", s.lodBias},
        {"subTexelBits", s.subTexelBits}, {"mipFractionBits", s.mipFractionBits}};
    j["tile"] = tile;
    j["uv"] = vec(t.uv);
    j["duvdx"] = vec(t.duvdx);
    j["duvdy"] = vec(t.duvdy);
    if (t.empty) {
        j["empty"] = true;
        j["value"] = vec(t.value);
        return j;
    }
    const TextureLevel& l0 = tex.levels[0];
    j["texelSpace"] = {t.uv.x * static_cast<T>(l0.width), t.uv.y * static_cast<T>(l0.height)};
    j["rhoMax"] = t.rhoMax;
    j["rhoMin"] = t.rhoMin;
    j["anisotropy"] = std::isfinite(static_cast<double>(t.anisotropy)) ? ordered_json(t.anisotropy)
                                                                       : ordered_json("inf");
    j["probeCount"] = t.probeCount;
    j["lambda"] = t.lambda;
    j["majorAxis"] = vec(t.majorAxis);
    j["level"] = t.level;
    j["nextLevel"] = t.nextLevel;
    j["levelWeight"] = t.levelWeight;
    if (t.filter == Filter::Nearest || t.filter == Filter::NearestLod0) {
        const TexelRead& r = t.probes[0].levels[0].texels[0];
        j["edgeDistance"] = vec(t.edgeDistance);
        j["nearestEdge"] = t.nearestEdge;
        char note[160];
        std::snprintf(note, sizeof note,
                      "texel (%d, %d) of %dx%d, %.4g texel from its edge along %s", r.i, r.j,
                      l0.width, l0.height, static_cast<double>(t.nearestEdge),
                      t.edgeDistance.x <= t.edgeDistance.y ? "u" : "v");
        j["note"] = note;
    }
    ordered_json probes = ordered_json::array();
    for (const ProbeReadT<T>& p : t.probes) {
        ordered_json pj;
        pj["uv"] = vec(p.uv);
        ordered_json levels = ordered_json::array();
        for (const LevelReadT<T>& l : p.levels) {
            levels.push_back(levelReport(l, t.filter));
        }
        pj["levels"] = levels;
        pj["value"] = vec(p.value);
        probes.push_back(pj);
    }
    j["probes"] = probes;
    j["value"] = vec(t.value);
    return j;
}

template ordered_json lookupReport(const std::string&, const Texture&, const SamplerDesc&, float,
                                   const LookupTraceT<float>&);
template ordered_json lookupReport(const std::string&, const Texture&, const SamplerDesc&, float,
                                   const LookupTraceT<double>&);

namespace {

// Pixel (x, y) of a test image: every channel's name and value.
ExrPixel testPixel(const std::string& file, int x, int y) {
    std::string ext = std::filesystem::path(file).extension().string();
    for (char& c : ext) {
        c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
    }
    if (ext == ".exr") {
        return readExrPixel(file, x, y);
    }
    const Image img = readImage(file);
    ExrPixel p;
    p.width = img.width;
    p.height = img.height;
    p.channels = img.channels;
    if (x >= img.width || y >= img.height) {
        throw InputError(file + ": pixel (" + std::to_string(x) + ", " + std::to_string(y) +
                         ") is outside the " + std::to_string(img.width) + "x" +
                         std::to_string(img.height) + " image");
    }
    const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(img.width) +
                          static_cast<std::size_t>(x);
    for (std::size_t c = 0; c < img.channels.size(); ++c) {
        p.values.push_back(img.values[i * img.channels.size() + c]);
    }
    return p;
}

} // namespace

ordered_json channelReport(const PixelChannels& ours, const std::string& testFile,
                           const std::string& map, int x, int y) {
    const ExrPixel test = testPixel(testFile, x, y);
    // The test's channel names as sandref calls them (--map TEST=REF), as sandref diff does.
    std::vector<std::string> names = test.channels;
    if (!map.empty()) {
        for (const auto& [from, to] : compare::parseChannelMap(map)) {
            const auto it = std::find(test.channels.begin(), test.channels.end(), from);
            if (it == test.channels.end()) {
                throw InputError(testFile + ": --map names channel '" + from +
                                 "', which the test image does not have");
            }
            names[static_cast<std::size_t>(it - test.channels.begin())] = to;
        }
    }
    bool glint = false;
    for (const auto& [n, v] : ours.values) {
        glint = glint || n == "glint.R";
    }
    ordered_json rows = ordered_json::array();
    ordered_json notInTest = ordered_json::array();
    std::vector<bool> used(names.size(), false);
    std::size_t beyond = 0;
    for (const auto& [name, v] : ours.values) {
        const auto it = std::find(names.begin(), names.end(), name);
        if (it == names.end()) {
            notInTest.push_back(name);
            continue;
        }
        const std::size_t k = static_cast<std::size_t>(it - names.begin());
        used[k] = true;
        const float t = test.values[k];
        const std::string layer = compare::layerOf(name);
        const bool loose = layer == "glint" ||
                           (ours.looseOceanSparkle && (layer == "ocean" || layer == "sparkle")) ||
                           (layer == "beauty" && name != "A" && glint && ours.sand);
        const compare::Tolerance row = loose ? compare::kLooseTolerance : compare::kStrictTolerance;
        const double ref = static_cast<double>(v), got = static_cast<double>(t);
        const bool within = row.passes(ref, got);
        beyond += within ? 0 : 1;
        ordered_json r;
        r["channel"] = name;
        if (test.channels[k] != name) {
            r["testChannel"] = test.channels[k];
        }
        r["sandref"] = v;
        r["test"] = t;
        r["difference"] = got - ref;
        r["row"] = loose ? "loose" : "strict";
        r["tolerance"] = row.abs + row.rel * std::fabs(ref);
        r["within"] = within;
        r["withinStrict"] = compare::kStrictTolerance.passes(ref, got);
        r["withinLoose"] = compare::kLooseTolerance.passes(ref, got);
        rows.push_back(r);
    }
    ordered_json notInSandref = ordered_json::array();
    for (std::size_t k = 0; k < names.size(); ++k) {
        if (!used[k]) {
            notInSandref.push_back(test.channels[k]);
        }
    }
    ordered_json c;
    c["file"] = testFile;
    c["channels"] = rows;
    c["beyondRow"] = beyond;
    c["notInTest"] = notInTest;
    c["notInSandref"] = notInSandref;
    return c;
}

namespace {

// The comparison as a table: channel, sandref, test, difference, row and verdict.
void printComparison(const ordered_json& c) {
    std::cout << "comparison with " << c["file"].get<std::string>() << ":\n";
    std::printf("  %-16s %-15s %-15s %-15s %-6s %s\n", "channel", "sandref", "test", "test-sandref",
                "row", "within");
    std::fflush(stdout);
    for (const ordered_json& r : c["channels"]) {
        std::string name = r["channel"].get<std::string>();
        if (r.contains("testChannel")) {
            name += " (" + r["testChannel"].get<std::string>() + ")";
        }
        std::printf("  %-16s %-15.9g %-15.9g %-15.9g %-6s %s\n", name.c_str(),
                    r["sandref"].get<double>(), r["test"].get<double>(),
                    r["difference"].get<double>(), r["row"].get<std::string>().c_str(),
                    r["within"].get<bool>() ? "yes" : "NO");
    }
    std::fflush(stdout);
    std::cout << "  beyondRow: " << c["beyondRow"].dump() << '\n';
    std::cout << "  notInTest: " << c["notInTest"].dump() << '\n';
    std::cout << "  notInSandref: " << c["notInSandref"].dump() << '\n';
}

} // namespace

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

void printReport(const ordered_json& report, bool asJson) {
    if (asJson) {
        std::cout << report.dump(2) << '\n';
        return;
    }
    ordered_json rest = report;
    rest.erase("comparison");
    printText(rest, 0);
    if (report.contains("comparison")) {
        printComparison(report["comparison"]);
    }
}

} // namespace sandref::cli

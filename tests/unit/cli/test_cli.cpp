// The command line tool end to end: exit codes, one-line errors, no partial or clobbered
// output, EXR channels and header attributes.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "support/cli.h"
#include "support/oiio_image.h"

namespace fs = std::filesystem;
using namespace sandref::test;

TEST_CASE("cli: --version and --help exit 0", "[cli]") {
    const fs::path d = tempDir("version");
    const Run v = run("--version", d);
    CHECK(v.status == 0);
    CHECK(v.out.find("sandref ") != std::string::npos);
    const Run h = run("render --help", d);
    CHECK(h.status == 0);
    CHECK(h.out.find("--set") != std::string::npos);
}

TEST_CASE("cli: usage errors exit 2 with one line", "[cli]") {
    const fs::path d = tempDir("usage");
    const Run r = run("render", d); // missing scene
    CHECK(r.status == 2);
    CHECK(lines(r.err) == 1);
    const Run r2 = run("render " + kSource + "/scenes/dunes.json --threads -3", d);
    CHECK(r2.status == 2);
    CHECK(lines(r2.err) == 1);
}

TEST_CASE("cli: an unknown command is a usage error whatever follows it", "[cli]") {
    const fs::path d = tempDir("unknown-command");
    const std::string expected =
        "sandref: unknown command 'nosuchcommand' (commands: render, merge, relight, textures, "
        "export-mesh, probe, bench, diff, suite, params; see sandref --help)\n";
    for (const char* args : {"nosuchcommand", "nosuchcommand --help", "--help nosuchcommand",
                             "nosuchcommand --version", "nosuchcommand render"}) {
        INFO(args);
        const Run r = run(args, d);
        CHECK(r.status == 2);
        CHECK(r.err == expected);
        CHECK(r.out.empty());
    }
    // A known command still answers --help.
    CHECK(run("params --help", d).status == 0);
}

TEST_CASE("cli: every bad scene exits 2 with one line and writes nothing", "[cli][bad-input]") {
    const fs::path d = tempDir("bad");
    const fs::path badDir = fs::path(kSource) / "tests/data/scene/bad";
    REQUIRE(fs::is_directory(badDir));
    int count = 0;
    for (const auto& e : fs::directory_iterator(badDir)) {
        if (e.path().extension() != ".json") {
            continue;
        }
        ++count;
        CAPTURE(e.path().filename().string());
        const fs::path exr = d / "bad.exr";
        const Run r = run("render " + e.path().string() + " -o " + exr.string(), d);
        CHECK(r.status == 2);
        CHECK(lines(r.err) == 1);
        // Names the file with the problem: the scene, or the OBJ file it references.
        const bool objContent = e.path().filename().string().rfind("obj_", 0) == 0;
        CHECK(r.err.find(objContent ? std::string(".obj:") : e.path().filename().string()) !=
              std::string::npos);
        CHECK_FALSE(fs::exists(exr));
        CHECK_FALSE(fs::exists(d / "bad.png"));
    }
    CHECK(count >= 20);
}

TEST_CASE("cli: a failed render does not clobber an existing output", "[cli][bad-input]") {
    const fs::path d = tempDir("clobber");
    const fs::path exr = d / "keep.exr";
    { std::ofstream(exr) << "previous"; }
    fs::path bad;
    for (const auto& e : fs::directory_iterator(fs::path(kSource) / "tests/data/scene/bad")) {
        if (e.path().extension() == ".json" && (bad.empty() || e.path() < bad)) {
            bad = e.path();
        }
    }
    REQUIRE_FALSE(bad.empty());
    const Run r = run("render " + bad.string() + " -o " + exr.string(), d);
    CHECK(r.status == 2);
    CHECK(slurp(exr) == "previous");
    // A missing scene file is bad input too.
    const Run m = run("render " + (d / "nope.json").string() + " -o " + exr.string(), d);
    CHECK(m.status == 2);
    CHECK(m.err.find("nope.json") != std::string::npos);
    CHECK(slurp(exr) == "previous");
    // An output folder that does not exist is refused before rendering.
    const Run o =
        run("render " + kSource + "/scenes/dunes.json -o " + (d / "no/such/x.exr").string(), d);
    CHECK(o.status == 2);
    CHECK(lines(o.err) == 1);
}

TEST_CASE("cli: render.exrCompression picks the EXR's compression; the pixels stay the same",
          "[cli][exr]") {
    const fs::path d = tempDir("exr-compression");
    std::vector<float> first;
    for (const char* c : {"piz", "zip", "zips", "none", "rle"}) {
        CAPTURE(c);
        const fs::path exr = d / (std::string(c) + ".exr");
        const Run r = run("render " + kSource + "/scenes/dunes.json --width 40 --height 24 -o " +
                              exr.string() + " --quiet --set render.exrCompression=" + c,
                          d);
        REQUIRE(r.status == 0);
        auto in = OIIO::ImageInput::open(exr.string());
        REQUIRE(in);
        CHECK(in->spec().get_string_attribute("compression") == c);
        std::vector<float> px(static_cast<std::size_t>(40 * 24 * in->spec().nchannels));
        REQUIRE(in->read_image(0, 0, 0, in->spec().nchannels, OIIO::TypeDesc::FLOAT, px.data()));
        if (first.empty()) {
            first = px;
        }
        CHECK(px == first);
    }
    const Run bad = run("render " + kSource + "/scenes/dunes.json --width 40 --height 24 -o " +
                            (d / "x.exr").string() + " --set render.exrCompression=dwaa",
                        d);
    CHECK(bad.status == 2);
    CHECK(lines(bad.err) == 1);
    CHECK_FALSE(fs::exists(d / "x.exr"));
}

TEST_CASE("cli: render writes the EXR channels and header attributes", "[cli][exr]") {
    const fs::path d = tempDir("exr");
    const fs::path exr = d / "small.exr";
    const Run r = run("render " + kSource + "/scenes/dunes.json --width 64 --height 36 -o " +
                          exr.string() + " --quiet",
                      d);
    REQUIRE(r.status == 0);
    CHECK(r.out.empty());
    REQUIRE(fs::exists(exr));
    REQUIRE(fs::exists(d / "small.png"));
    auto in = OIIO::ImageInput::open(exr.string());
    REQUIRE(in);
    const OIIO::ImageSpec& spec = in->spec();
    CHECK(spec.width == 64);
    CHECK(spec.height == 36);
    CHECK(spec.format == OIIO::TypeDesc::FLOAT);
    CHECK(spec.get_string_attribute("compression") == "rle"); // the default, lossless
    for (const char* name :
         {"R",         "G",     "B",        "A",         "Z",         "N.X",
          "N.Y",       "N.Z",   "albedo.R", "albedo.G",  "albedo.B",  "roughness",
          "metalness", "uv.U",  "uv.V",     "diffuse.R", "diffuse.G", "diffuse.B",
          "glint.R",   "rim.R", "ocean.R",  "Nshade.X",  "Nshade.Y",  "Nshade.Z"}) {
        CAPTURE(name);
        CHECK(spec.channelindex(name) >= 0);
    }
    CHECK(spec.channelindex("sparkle.R") < 0); // off in the default scene: no buffer, no channel
    CHECK(spec.get_string_attribute("sandref:version") == SANDREF_VERSION);
    CHECK(spec.get_string_attribute("sandref:sceneSha256").size() == 64);
    CHECK(spec.get_string_attribute("sandref:settings").find("\"camera\"") != std::string::npos);
    CHECK(spec.find_attribute("worldToCamera") != nullptr);
    CHECK(spec.find_attribute("worldToNDC") != nullptr);
    CHECK(spec.find_attribute("renderTimeSeconds") != nullptr);
    CHECK(spec.get_float_attribute("sandref:samplesPerPixel") == 1.0f);
    CHECK(spec.get_string_attribute("sandref:pixelSampling") == "1 sample at the pixel centre");
    // No temporary files are left behind.
    int files = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(d)) {
        ++files;
    }
    CHECK(files == 4); // small.exr, small.png, stdout.txt, stderr.txt
}

TEST_CASE("cli: probe reports the pixel's values, consistent with the render", "[cli][probe]") {
    const fs::path d = tempDir("probe");
    const std::string scene = kSource + "/scenes/dunes.json --width 96 --height 54";
    const Run r = run("probe " + scene + " 48 40 --json", d);
    REQUIRE(r.status == 0);
    const auto j = nlohmann::json::parse(r.out);
    REQUIRE(j.at("covered").get<bool>());
    const auto& total = j.at("lighting").at("total");
    const auto& acc = j.at("post").at("accumulation");
    // The probe re-evaluates the pixel with the trace on: it must reproduce the lighting pass.
    for (int c = 0; c < 3; ++c) {
        CHECK(total.at(c).get<double>() == acc.at(c).get<double>());
    }
    CHECK(acc.at(3).get<double>() == 1.0);
    double sum[3];
    for (int c = 0; c < 3; ++c) {
        sum[c] = j.at("lighting").at("ambient").at(c).get<double>();
    }
    for (const char* layer : {"diffuse", "ocean", "glint", "sparkle", "rim"}) {
        for (int c = 0; c < 3; ++c) {
            sum[c] += j.at("lighting").at("layers").at(layer).at(c).get<double>();
        }
    }
    for (int c = 0; c < 3; ++c) { // Lo = ambient + sum of layers, to float rounding
        CHECK(sum[c] == Approx(total.at(c).get<double>()).epsilon(1e-6));
    }
    CHECK(j.at("lighting").at("lights").size() == 1);
    CHECK(j.at("gbuffer").contains("normalMaps")); // the glitter map is on in the default scene
    CHECK(j.at("post").at("mode") == "compose");
    // Sky pixel: not covered, background.
    const Run sky = run("probe " + scene + " 48 2 --json", d);
    REQUIRE(sky.status == 0);
    CHECK_FALSE(nlohmann::json::parse(sky.out).at("covered").get<bool>());
    // Text form and a pixel outside the image.
    const Run text = run("probe " + scene + " 48 40", d);
    CHECK(text.status == 0);
    CHECK(text.out.find("shadingNormal") != std::string::npos);
    const Run out = run("probe " + scene + " 96 0", d);
    CHECK(out.status == 2);
    CHECK(lines(out.err) == 1);
}

TEST_CASE("cli: textures exports every texture and mip level with a manifest", "[cli][textures]") {
    const fs::path d = tempDir("textures");
    const fs::path outDir = d / "tex";
    const Run r =
        run("textures " + kSource + "/scenes/all-layers.json --out " + outDir.string(), d);
    REQUIRE(r.status == 0);
    REQUIRE(fs::exists(outDir / "manifest.json"));
    const auto m = nlohmann::json::parse(slurp(outDir / "manifest.json"));
    // all-layers uses the glitter map, the sparkle map and both detail maps.
    std::size_t files = 0;
    for (const auto& e : fs::directory_iterator(outDir)) {
        files += e.path().extension() == ".png" ? 1u : 0u;
    }
    CHECK(files == 11u + 10u + 10u + 10u); // 1024^2 -> 1 (11 levels), three 512^2 chains
    CHECK(m.dump().find("glitter") != std::string::npos);
    CHECK(m.dump().find("sparkle") != std::string::npos);
}

namespace {

// Every channel of an EXR, as floats.
std::vector<float> exrPixels(const fs::path& exr, int& channels) {
    auto in = OIIO::ImageInput::open(exr.string());
    REQUIRE(in);
    const OIIO::ImageSpec spec = in->spec();
    channels = spec.nchannels;
    std::vector<float> px(static_cast<std::size_t>(spec.width) * spec.height * spec.nchannels);
    REQUIRE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data()));
    return px;
}

} // namespace

TEST_CASE("cli: --sampling nearestLod0 renders as the per-map --set overrides do",
          "[cli][sampling]") {
    const fs::path d = tempDir("sampling");
    const std::string scene = kSource + "/scenes/all-layers.json --width 64 --height 36 --quiet";
    const std::string m = "materials.sand.";
    const Run a =
        run("render " + scene + " --sampling nearestLod0 -o " + (d / "a.exr").string(), d);
    const Run b = run("render " + scene + " --set " + m + "glitter.sampler.filter=nearestLod0" +
                          " --set " + m + "sparkleMap.sampler.filter=nearestLod0" + " --set " + m +
                          "detail.sampler.filter=nearestLod0 -o " + (d / "b.exr").string(),
                      d);
    const Run c = run("render " + scene + " -o " + (d / "c.exr").string(), d);
    REQUIRE(a.status == 0);
    REQUIRE(b.status == 0);
    REQUIRE(c.status == 0);
    int ca = 0, cb = 0, cc = 0;
    const std::vector<float> pa = exrPixels(d / "a.exr", ca);
    const std::vector<float> pb = exrPixels(d / "b.exr", cb);
    const std::vector<float> pc = exrPixels(d / "c.exr", cc);
    REQUIRE(ca == cb);
    REQUIRE(pa.size() == pb.size());
    CHECK(std::memcmp(pa.data(), pb.data(), pa.size() * sizeof(float)) == 0);
    CHECK(pa != pc); // the default samplers filter: the switch did change the image
    const Run bad = run("render " + scene + " --sampling sharp -o " + (d / "x.exr").string(), d);
    CHECK(bad.status == 2);
    CHECK(lines(bad.err) == 1);
    CHECK(bad.err.find("--sampling") != std::string::npos);
    CHECK_FALSE(fs::exists(d / "x.exr"));
}

namespace {

using Image = sandref::test::OiioImage;

// Probes (x, y) and checks every value the EXR and the PNG also hold, bit for bit.
nlohmann::json probeMatches(const std::string& scene, const Image& exr, const Image& png, int x,
                            int y, const fs::path& d) {
    const Run r =
        run("probe " + scene + " " + std::to_string(x) + " " + std::to_string(y) + " --json", d);
    REQUIRE(r.status == 0);
    const auto j = nlohmann::json::parse(r.out);
    INFO("pixel " << x << "," << y);
    const auto f = [](const nlohmann::json& v) { return static_cast<float>(v.get<double>()); };
    const auto& acc = j.at("post").at("accumulation");
    const char* rgba[] = {"R", "G", "B", "A"};
    for (int c = 0; c < 4; ++c) {
        CHECK(f(acc.at(c)) == exr.at(x, y, rgba[c]));
    }
    const auto& srgb = j.at("post").at("srgb8");
    for (int c = 0; c < 3; ++c) {
        // The PNG holds 8-bit codes, read back as code / 255.
        CHECK(srgb.at(c).get<int>() ==
              static_cast<int>(std::lround(png.at(x, y, rgba[c]) * 255.0f)));
    }
    if (j.at("covered").get<bool>()) {
        const auto& g = j.at("gbuffer");
        CHECK(f(g.at("viewDepth")) == exr.at(x, y, "Z"));
        const char* xyz[] = {"X", "Y", "Z"};
        for (int c = 0; c < 3; ++c) {
            CHECK(f(g.at("geoNormal").at(c)) == exr.at(x, y, std::string("N.") + xyz[c]));
            CHECK(f(g.at("shadingNormal").at(c)) == exr.at(x, y, std::string("Nshade.") + xyz[c]));
            CHECK(f(g.at("albedo").at(c)) == exr.at(x, y, std::string("albedo.") + "RGB"[c]));
        }
        for (const auto& [layer, v] : j.at("lighting").at("layers").items()) {
            if (exr.spec.channelindex(layer + ".R") >= 0) {
                for (int c = 0; c < 3; ++c) {
                    CHECK(f(v.at(c)) == exr.at(x, y, layer + "." + "RGB"[c]));
                }
            }
        }
    } else {
        CHECK(exr.at(x, y, "A") == 0.0f);
    }
    return j;
}

} // namespace

TEST_CASE("cli: probe values equal the full render's at edges, the horizon and point lights",
          "[cli][probe]") {
    const fs::path d = tempDir("probe-exact");
    // dunes (one sun), night (point lights), pillar (an OBJ on meshUV), all-layers (bloom: the
    // probe renders the whole frame); odd and even pixels, image corners.
    for (const char* name : {"dunes", "night", "pillar", "all-layers"}) {
        INFO("scene " << name);
        const std::string scene =
            kSource + "/scenes/" + name + ".json --width 96 --height 54 --tile 16";
        const fs::path exr = d / (std::string(name) + ".exr");
        const Run r = run("render " + scene + " -o " + exr.string() + " --quiet", d);
        REQUIRE(r.status == 0);
        const Image e(exr), p(d / (std::string(name) + ".png"));
        int covered = 0, edges = 0;
        std::int64_t lastTri = -1;
        // A run of neighbours along one row (triangle edges cross it), then scattered pixels.
        for (int x = 42; x < 50; ++x) {
            const auto j = probeMatches(scene, e, p, x, 41, d);
            const std::int64_t tri = j.at("covered").get<bool>()
                                         ? j.at("gbuffer").at("setupTriangle").get<std::int64_t>()
                                         : -2;
            edges += lastTri != -1 && tri != lastTri ? 1 : 0;
            lastTri = tri;
            covered += j.at("covered").get<bool>() ? 1 : 0;
        }
        for (const auto& [x, y] : {std::pair{0, 0}, {95, 53}, {13, 27}, {60, 20}, {77, 50}}) {
            covered += probeMatches(scene, e, p, x, y, d).at("covered").get<bool>() ? 1 : 0;
        }
        CHECK(covered > 6);
        CHECK(edges > 0); // the row crosses at least one triangle edge
    }
    // The horizon of the default scene: a column from sky into sand, so some quads are only
    // partly covered.
    const std::string dunes = kSource + "/scenes/dunes.json --width 96 --height 54 --tile 16";
    const Image e(d / "dunes.exr"), p(d / "dunes.png");
    int sky = 0, sand = 0;
    for (int y = 0; y < 54; y += 3) {
        (e.at(30, y, "A") == 0.0f ? sky : sand) += 1;
    }
    REQUIRE(sky > 0);
    REQUIRE(sand > 0);
    for (int y = 1; y < 54; ++y) {
        if (e.at(30, y, "A") != e.at(30, y - 1, "A")) {
            for (int k = -2; k <= 1; ++k) {
                if (y + k >= 0 && y + k < 54) {
                    (void)probeMatches(dunes, e, p, 30 + (k & 1), y + k, d);
                }
            }
        }
    }
}

TEST_CASE("cli: --spp renders supersampled and says so in the EXR header", "[cli][exr][samples]") {
    const fs::path d = tempDir("spp");
    const fs::path exr = d / "ss.exr";
    const std::string scene = kSource + "/scenes/dunes.json --width 32 --height 18 ";
    Run r = run("render " + scene + "--spp 4 -o " + exr.string() + " --quiet --stats", d);
    REQUIRE(r.status == 0);
    CHECK(r.err.find("samples: 4 per pixel, box filter; views 5") != std::string::npos);
    {
        auto in = OIIO::ImageInput::open(exr.string());
        REQUIRE(in);
        CHECK(in->spec().get_float_attribute("sandref:samplesPerPixel") == 4.0f);
        CHECK(in->spec().get_string_attribute("sandref:pixelSampling") ==
              "4 samples per pixel, box filter over the pixel");
    }
    r = run(
        "render " + scene +
            "--spp 16 --set render.pixelFilter.type=gaussian --set render.pixelFilter.radius=1.5 "
            "-o " +
            exr.string() + " --quiet",
        d);
    REQUIRE(r.status == 0);
    {
        auto in = OIIO::ImageInput::open(exr.string());
        REQUIRE(in);
        CHECK(in->spec().get_string_attribute("sandref:pixelSampling") ==
              "16 samples per pixel, gaussian filter of radius 1.5 px");
    }
    // --spp is validated like the key it sets (probe computes any count: test_cli_probe.cpp).
    r = run("render " + scene + "--spp 3 -o " + exr.string(), d);
    CHECK(r.status == 2);
    CHECK(r.err == "sandref: error: --spp: must be a power of two (got 3)\n");
}

TEST_CASE("cli: --precision and --truth render in double and say so in the EXR header",
          "[cli][exr][precision]") {
    const fs::path d = tempDir("precision");
    const fs::path exr = d / "p.exr";
    const std::string scene = kSource + "/scenes/dunes.json --width 32 --height 18 ";
    Run r =
        run("render " + scene + "--precision double -o " + exr.string() + " --quiet --stats", d);
    REQUIRE(r.status == 0);
    CHECK(r.err.find("precision: double") != std::string::npos);
    {
        auto in = OIIO::ImageInput::open(exr.string());
        REQUIRE(in);
        CHECK(in->spec().get_string_attribute("sandref:precision") == "double");
        CHECK(in->spec().get_string_attribute("sandref:mode") == "custom");
    }
    // --truth, with the sample count lowered after it for the test's sake: still double and box.
    r = run("render " + scene + "--truth -o " + exr.string() + " --quiet", d);
    REQUIRE(r.status == 0);
    {
        auto in = OIIO::ImageInput::open(exr.string());
        REQUIRE(in);
        CHECK(in->spec().get_string_attribute("sandref:mode") == "truth");
        CHECK(in->spec().get_float_attribute("sandref:samplesPerPixel") == 256.0f);
        CHECK(in->spec().get_string_attribute("sandref:pixelSampling") ==
              "256 samples per pixel, box filter over the pixel");
    }
    r = run("render " + scene + "--truth --spp 4 -o " + exr.string() + " --quiet", d);
    REQUIRE(r.status == 0);
    {
        auto in = OIIO::ImageInput::open(exr.string());
        REQUIRE(in);
        CHECK(in->spec().get_string_attribute("sandref:precision") == "double");
        CHECK(in->spec().get_float_attribute("sandref:samplesPerPixel") == 4.0f);
    }
    r = run("render " + scene + "--precision quad -o " + exr.string(), d);
    CHECK(r.status == 2);
    CHECK(r.err.rfind("sandref: error: --precision: ", 0) == 0);
}

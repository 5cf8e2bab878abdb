// The command line tool end to end: exit codes, one-line errors, no partial or clobbered
// output, EXR channels and header attributes.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <OpenImageIO/imageio.h>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "support/cli.h"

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
    CHECK(spec.get_string_attribute("compression") == "zip");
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

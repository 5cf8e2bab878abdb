// `sandref relight` and `sandref probe --gbuffer`: the lighting pass and post on a stored
// G-buffer reproduce `sandref render` bit for bit (every shipped scene, stored and reconstructed
// positions), the GPU input variants (renamed channels, unorm normals, bottom-up rows, half
// channels, no material id) give exactly the expected images, and every missing or bad input is
// one error line, exit status 2, no output file.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "relight_support.h"
#include "sandref/image/image.h"
#include "support/cli.h"

namespace fs = std::filesystem;
using namespace sandref;
using namespace sandref::test;
using namespace sandref::test::relightfiles;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

namespace {

std::string firstLine(const std::string& s) {
    return s.substr(0, s.find('\n'));
}

// The schema table's line (as relight prints it) that starts with `channels`.
std::string schemaTableLine(const std::string& channels) {
    return "\n  " + channels + "  ";
}

// Values that differ in their bits, channel `name` of a against b.
std::size_t bitDifferences(const Image& a, const Image& b, const std::string& name) {
    const int ia = a.channelIndex(name), ib = b.channelIndex(name);
    REQUIRE(ia >= 0);
    REQUIRE(ib >= 0);
    REQUIRE(a.pixels() == b.pixels());
    std::size_t diff = 0;
    for (std::size_t p = 0; p < a.pixels(); ++p) {
        const float va = a.values[p * a.channels.size() + static_cast<std::size_t>(ia)];
        const float vb = b.values[p * b.channels.size() + static_cast<std::size_t>(ib)];
        diff += std::bit_cast<std::uint32_t>(va) != std::bit_cast<std::uint32_t>(vb) ? 1u : 0u;
    }
    return diff;
}

bool isLightingChannel(const std::string& c) {
    for (const char* p : {"diffuse.", "ocean.", "glint.", "sparkle.", "rim.", "compose.", "P."}) {
        if (c.starts_with(p)) {
            return true;
        }
    }
    return c == "R" || c == "G" || c == "B" || c == "A";
}

// Every channel of the relit file equals the same channel of the render, bit for bit; the relit
// file holds exactly the lighting pass's channels (beauty, layers, compose, P) of the render.
void requireSameLighting(const fs::path& rendered, const fs::path& relit) {
    const Image a = readImage(rendered.string());
    const Image b = readImage(relit.string());
    std::vector<std::string> expected;
    for (const std::string& c : a.channels) {
        if (isLightingChannel(c)) {
            expected.push_back(c);
        }
    }
    CHECK(b.channels == expected);
    CHECK(expected.size() >= 4u + 3u + 3u + 3u);
    for (const std::string& c : b.channels) {
        INFO(relit.string() << " channel " << c);
        CHECK(bitDifferences(a, b, c) == 0u);
    }
    // The PNG is the same 8-bit image.
    CHECK(slurp(fs::path(rendered).replace_extension(".png")).size() > 0);
    const Image pa = readImage(fs::path(rendered).replace_extension(".png"));
    const Image pb = readImage(fs::path(relit).replace_extension(".png"));
    CHECK(pa.values == pb.values);
}

} // namespace

TEST_CASE("relight: every shipped scene reproduces render bit for bit", "[cli][relight]") {
    for (const char* scene : {"dunes", "snow", "night", "all-layers", "pillar"}) {
        INFO(scene);
        const fs::path d = tempDir(std::string("relight-") + scene);
        const fs::path gb = renderSmall(scene, d);
        // Stored P.* (preferred when present) ...
        const Run stored = relight(gb, scene, d / "stored.exr", "-q", d);
        INFO(stored.err);
        REQUIRE(stored.status == 0);
        requireSameLighting(gb, d / "stored.exr");
        // ... and P reconstructed from windowDepth (spec §2) give the same images.
        const Run rec = relight(gb, scene, d / "rec.exr", "--position reconstruct", d);
        INFO(rec.err);
        REQUIRE(rec.status == 0);
        CHECK_THAT(rec.out, Contains("position reconstructed"));
        requireSameLighting(gb, d / "rec.exr");
        const Run st = relight(gb, scene, d / "stored2.exr", "", d);
        CHECK_THAT(st.out, Contains("position stored"));
        fs::remove_all(d);
    }
}

TEST_CASE("relight: --precision double shades the stored G-buffer in double",
          "[cli][relight][precision]") {
    const fs::path d = tempDir("relight-double");
    const fs::path gb = renderSmall("all-layers", d);
    Run r = relight(gb, "all-layers", d / "f.exr", "-q", d);
    REQUIRE(r.status == 0);
    r = relight(gb, "all-layers", d / "d.exr", "-q --precision double", d);
    INFO(r.err);
    REQUIRE(r.status == 0);
    r = relight(gb, "all-layers", d / "d1.exr", "-q --precision double --threads 1", d);
    REQUIRE(r.status == 0);
    const Image f = readImage((d / "f.exr").string());
    const Image dbl = readImage((d / "d.exr").string());
    const Image dbl1 = readImage((d / "d1.exr").string());
    REQUIRE(f.channels == dbl.channels);
    CHECK(dbl.values == dbl1.values); // any thread count, the same bits
    // The inputs are the same float planes, so the difference is the lighting's float arithmetic
    // alone: within the whole-pixel bound of docs/accuracy.md §1, 1e-5 + 4 u e |d| with the
    // largest exponent of the scene (e = 512), and not zero.
    const double bound = 4.0 * 0x1p-24 * 512.0;
    std::size_t differ = 0;
    for (std::size_t c = 0; c < f.channels.size(); ++c) {
        const std::string& name = f.channels[c];
        if (name.starts_with("P.") || name.starts_with("compose.")) {
            continue;
        }
        INFO(name);
        double worst = 0.0;
        for (std::size_t p = 0; p < f.pixels(); ++p) {
            const double a = f.values[p * f.channels.size() + c];
            const double b = dbl.values[p * f.channels.size() + c];
            worst = std::max(worst, std::abs(a - b) / (1e-5 + bound * std::abs(b)));
            differ += a != b ? 1 : 0;
        }
        CHECK(worst <= 1.0);
    }
    CHECK(differ > 0);
}

TEST_CASE("relight: P.* dropped from the file reconstructs from windowDepth", "[cli][relight]") {
    const fs::path d = tempDir("relight-nop");
    const fs::path gb = renderSmall("pillar", d);
    const Image img = readImage(gb.string());
    writeEdited(img, d / "nop.exr", [](const std::string& c, std::vector<float>&) {
        return c.starts_with("P.") ? std::string() : c;
    });
    const Run r = relight(d / "nop.exr", "pillar", d / "out.exr", "", d);
    INFO(r.err);
    REQUIRE(r.status == 0);
    CHECK_THAT(r.out, Contains("position reconstructed"));
    requireSameLighting(gb, d / "out.exr");
    // --position stored now has nothing to read.
    const Run s = relight(d / "nop.exr", "pillar", d / "s.exr", "--position stored", d);
    CHECK(s.status == 2);
    CHECK(firstLine(s.err) == "sandref: error: " + (d / "nop.exr").string() +
                                  ": 3 channels missing: 'P.X': the world position; 'P.Y': the "
                                  "world position; 'P.Z': the world position");
    CHECK_THAT(s.err, Contains("\nthe G-buffer schema"));
    CHECK_FALSE(fs::exists(d / "s.exr"));
}

TEST_CASE("relight: GPU channel names through --map", "[cli][relight]") {
    const fs::path d = tempDir("relight-map");
    const fs::path gb = renderSmall("pillar", d);
    const Image img = readImage(gb.string());
    const std::map<std::string, std::string> rename{
        {"Nshade.X", "gN.x"},     {"Nshade.Y", "gN.y"},     {"Nshade.Z", "gN.z"},
        {"albedo.R", "g0.r"},     {"albedo.G", "g0.g"},     {"albedo.B", "g0.b"},
        {"roughness", "g2.r"},    {"sparkleValue", "g2.b"}, {"sandMask", "g0.a"},
        {"windowDepth", "depth"}, {"materialId", "matId"}};
    writeEdited(img, d / "gpu.exr", [&](const std::string& c, std::vector<float>&) {
        if (c.starts_with("P.")) {
            return std::string(); // a GPU dump without positions
        }
        const auto it = rename.find(c);
        return it == rename.end() ? c : it->second;
    });
    std::string map;
    for (const auto& [ours, theirs] : rename) {
        map += (map.empty() ? "" : ",") + ours + "=" + theirs;
    }
    const Run r = relight(d / "gpu.exr", "pillar", d / "out.exr", "--map " + map, d);
    INFO(r.err);
    REQUIRE(r.status == 0);
    requireSameLighting(gb, d / "out.exr");
    // The same map as a JSON file (sandref diff's syntax).
    nlohmann::json j = nlohmann::json::object();
    for (const auto& [ours, theirs] : rename) {
        j[ours] = theirs;
    }
    std::ofstream(d / "map.json") << j.dump();
    const Run rj =
        relight(d / "gpu.exr", "pillar", d / "outj.exr", "--map " + (d / "map.json").string(), d);
    REQUIRE(rj.status == 0);
    requireSameLighting(gb, d / "outj.exr");
    // Without the map the first channel looked for (the depth, as the file has no P.*) is
    // missing.
    const Run miss = relight(d / "gpu.exr", "pillar", d / "miss.exr", "", d);
    CHECK(miss.status == 2);
    CHECK(firstLine(miss.err) ==
          "sandref: error: " + (d / "gpu.exr").string() +
              ": 8 channels missing: 'windowDepth': the depth (--depth window), needed to "
              "reconstruct the position (no P.X, P.Y, P.Z, or --position reconstruct); "
              "'Nshade.X': the shading normal; 'Nshade.Y': the shading normal; 'Nshade.Z': the "
              "shading normal; 'albedo.R': the albedo; 'albedo.G': the albedo; 'albedo.B': the "
              "albedo; 'materialId': the material index (the scene has 2 materials)");
    CHECK_THAT(miss.err,
               Contains("\nthe file's channels: A, B, G, N.X, N.Y, N.Z, R, Z, compose.B, "));
    CHECK_THAT(miss.err, Contains(schemaTableLine("Nshade.X, Nshade.Y, Nshade.Z")));
    // A map onto a name the file does not have names both.
    const Run bad = relight(d / "gpu.exr", "pillar", d / "bad.exr",
                            "--map windowDepth=depth,Nshade.X=nx,Nshade.Y=gN.y,Nshade.Z=gN.z", d);
    CHECK(bad.status == 2);
    CHECK(firstLine(bad.err) ==
          "sandref: error: " + (d / "gpu.exr").string() +
              ": 5 channels missing: 'nx' (read for Nshade.X through --map): the shading normal; "
              "'albedo.R': the albedo; 'albedo.G': the albedo; 'albedo.B': the albedo; "
              "'materialId': the material index (the scene has 2 materials)");
    CHECK(listFolder(d) == std::vector<std::string>{"gpu.exr", "map.json", "out.exr", "out.png",
                                                    "outj.exr", "outj.png", "render.exr",
                                                    "render.png"});
}

TEST_CASE("relight: unorm normals decode as 2c - 1", "[cli][relight]") {
    const fs::path d = tempDir("relight-unorm");
    const fs::path gb = renderSmall("dunes", d);
    const Image img = readImage(gb.string());
    // The unorm file, and the signed file that holds exactly what decoding it gives.
    writeEdited(img, d / "unorm.exr", [](const std::string& c, std::vector<float>& v) {
        if (c.starts_with("Nshade.")) {
            for (float& f : v) {
                f = f * 0.5f + 0.5f;
            }
        }
        return c;
    });
    writeEdited(img, d / "signed.exr", [](const std::string& c, std::vector<float>& v) {
        if (c.starts_with("Nshade.")) {
            for (float& f : v) {
                f = 2.0f * (f * 0.5f + 0.5f) - 1.0f;
            }
        }
        return c;
    });
    const Run u = relight(d / "unorm.exr", "dunes", d / "u.exr", "--normal-encoding unorm", d);
    INFO(u.err);
    REQUIRE(u.status == 0);
    REQUIRE(relight(d / "signed.exr", "dunes", d / "s.exr", "", d).status == 0);
    requireSameLighting(d / "s.exr", d / "u.exr");
    // Read as signed, the unorm normals fail the geometry check; past it they shade
    // differently (the option is not a no-op).
    CHECK(relight(d / "unorm.exr", "dunes", d / "wrong.exr", "", d).status == 2);
    REQUIRE(relight(d / "unorm.exr", "dunes", d / "wrong.exr", "--no-geometry-check", d).status ==
            0);
    const Image a = readImage((d / "s.exr").string());
    const Image b = readImage((d / "wrong.exr").string());
    CHECK(bitDifferences(a, b, "R") > 1000u);
}

TEST_CASE("relight: bottom-up rows with --flip-y", "[cli][relight]") {
    const fs::path d = tempDir("relight-flip");
    const fs::path gb = renderSmall("night", d);
    const Image img = readImage(gb.string());
    writeEdited(img, d / "gl.exr", keep, false, /*flipRows=*/true);
    const Run r = relight(d / "gl.exr", "night", d / "out.exr", "--flip-y", d);
    INFO(r.err);
    REQUIRE(r.status == 0);
    requireSameLighting(gb, d / "out.exr"); // the output is top-down again
}

TEST_CASE("relight: half channels read as their float values", "[cli][relight]") {
    const fs::path d = tempDir("relight-half");
    const fs::path gb = renderSmall("snow", d);
    const Image img = readImage(gb.string());
    writeEdited(img, d / "half.exr", keep, /*half=*/true);
    // The same values as float: what OpenImageIO converts the half file to.
    const Image h = readImage((d / "half.exr").string());
    writeEdited(h, d / "float.exr", keep);
    const Run rh = relight(d / "half.exr", "snow", d / "h.exr", "", d);
    INFO(rh.err);
    REQUIRE(rh.status == 0);
    REQUIRE(relight(d / "float.exr", "snow", d / "f.exr", "", d).status == 0);
    requireSameLighting(d / "f.exr", d / "h.exr");
    // Half positions are coarse: the half file shades differently from the float render.
    const Image a = readImage(gb.string());
    const Image b = readImage((d / "h.exr").string());
    CHECK(bitDifferences(a, b, "R") > 0u);
}

TEST_CASE("relight: a single-material scene needs no material id", "[cli][relight]") {
    const fs::path d = tempDir("relight-noid");
    const fs::path gb = renderSmall("dunes", d);
    const Image img = readImage(gb.string());
    // Coverage from windowDepth < 1 ...
    writeEdited(img, d / "noid.exr", [](const std::string& c, std::vector<float>&) {
        return c == "materialId" || c == "sandMask" ? std::string() : c;
    });
    const Run r = relight(d / "noid.exr", "dunes", d / "out.exr", "", d);
    INFO(r.err);
    REQUIRE(r.status == 0);
    requireSameLighting(gb, d / "out.exr");
    // ... or, with neither id nor depth, from A.
    writeEdited(img, d / "alpha.exr", [](const std::string& c, std::vector<float>&) {
        return c == "materialId" || c == "sandMask" || c == "windowDepth" ? std::string() : c;
    });
    const Run ra = relight(d / "alpha.exr", "dunes", d / "outa.exr", "", d);
    INFO(ra.err);
    REQUIRE(ra.status == 0);
    requireSameLighting(gb, d / "outa.exr");
}

TEST_CASE("relight: missing and bad input is one line, status 2, no output", "[cli][relight]") {
    const fs::path d = tempDir("relight-errors");
    const fs::path gb = renderSmall("pillar", d);
    const Image img = readImage(gb.string());
    const auto without = [&](const std::string& name, const std::string& drop) {
        const fs::path p = d / name;
        writeEdited(img, p, [&](const std::string& c, std::vector<float>&) {
            return c.starts_with(drop) ? std::string() : c;
        });
        return p;
    };
    const auto expectError = [&](const Run& r, const std::string& message) {
        CHECK(r.status == 2);
        CHECK(firstLine(r.err) == "sandref: error: " + message);
        CHECK((lines(r.err) == 1 || r.err.find("\nthe G-buffer schema") != std::string::npos));
        CHECK(r.out.empty());
        CHECK_FALSE(fs::exists(d / "out.exr"));
        CHECK_FALSE(fs::exists(d / "out.png"));
    };
    const fs::path noNy = without("no-ny.exr", "Nshade.Y");
    expectError(relight(noNy, "pillar", d / "out.exr", "", d),
                noNy.string() + ": no channel 'Nshade.Y': the shading normal");
    const fs::path noAlbedo = without("no-albedo.exr", "albedo.");
    expectError(relight(noAlbedo, "pillar", d / "out.exr", "", d),
                noAlbedo.string() + ": 3 channels missing: 'albedo.R': the albedo; 'albedo.G': the "
                                    "albedo; 'albedo.B': the albedo");
    const fs::path noId = without("no-id.exr", "materialId");
    expectError(relight(noId, "pillar", d / "out.exr", "", d),
                noId.string() +
                    ": no channel 'materialId': the material index (the scene has 2 materials)");
    const fs::path noDepth = without("no-depth.exr", "windowDepth");
    expectError(relight(noDepth, "pillar", d / "out.exr", "--position reconstruct", d),
                noDepth.string() +
                    ": no channel 'windowDepth': the depth (--depth window), needed to "
                    "reconstruct the position (no P.X, P.Y, P.Z, or --position reconstruct)");
    const fs::path partial = without("partial.exr", "P.Z");
    expectError(relight(partial, "pillar", d / "out.exr", "", d),
                partial.string() + ": no channel 'P.Z': the world position");
    // pillar's stone is Oren-Nayar? Its sand material reads no roughness; dunes' glitter none.
    // A material id that is not an index.
    const fs::path badId = d / "bad-id.exr";
    writeEdited(img, badId, [](const std::string& c, std::vector<float>& v) {
        if (c == "materialId") {
            for (float& f : v) {
                f = f >= 0.0f ? 7.0f : f;
            }
        }
        return c;
    });
    {
        const Run r = relight(badId, "pillar", d / "out.exr", "", d);
        CHECK(r.status == 2);
        CHECK_THAT(r.err, StartsWith("sandref: error: " + badId.string() +
                                     ": channel 'materialId', pixel ("));
        CHECK_THAT(r.err, Contains("is not -1 or a material index 0..1"));
    }
    // A sand mask that contradicts the material.
    const fs::path badMask = d / "bad-mask.exr";
    writeEdited(img, badMask, [](const std::string& c, std::vector<float>& v) {
        if (c == "sandMask") {
            for (float& f : v) {
                f = 1.0f;
            }
        }
        return c;
    });
    {
        const Run r = relight(badMask, "pillar", d / "out.exr", "", d);
        CHECK(r.status == 2);
        CHECK_THAT(r.err, Contains("channel 'sandMask', pixel ("));
        CHECK_THAT(r.err, Contains("1 but material 'stone' is not sand"));
    }
    // A size other than the file's.
    expectError(relight(gb, "pillar", d / "out.exr", "--width 320 --height 180", d),
                gb.string() + ": the G-buffer is 160x90, the render size given is 320x180");
    // An 8-bit image is no G-buffer; a missing file is unreadable.
    expectError(relight(d / "render.png", "pillar", d / "out.exr", "", d),
                (d / "render.png").string() +
                    ": stores integer pixels; a G-buffer must be a float (or half) image such as "
                    "an EXR");
    expectError(relight(d / "none.exr", "pillar", d / "out.exr", "", d),
                (d / "none.exr").string() + ": No such file or directory");
    // An output that names the input.
    expectError(relight(gb, "pillar", gb, "", d),
                gb.string() + ": names the input '" + gb.string() + "'; it would be overwritten");
    // An old output is left as it was.
    std::ofstream(d / "old.exr") << "old";
    const Run r = relight(noNy, "pillar", d / "old.exr", "", d);
    CHECK(r.status == 2);
    CHECK(slurp(d / "old.exr") == "old");
}

TEST_CASE("probe --gbuffer prints the values of the rendered frame's probe", "[cli][probe]") {
    const fs::path d = tempDir("probe-gbuffer");
    for (const char* scene : {"pillar", "night"}) {
        INFO(scene);
        const fs::path gb = renderSmall(scene, d);
        for (const auto& [x, y] : {std::pair{80, 60}, std::pair{30, 70}, std::pair{5, 3}}) {
            INFO("pixel " << x << ", " << y);
            const std::string at = " " + std::to_string(x) + " " + std::to_string(y);
            const Run a = run("probe " + scenePath(scene) + at + kSize + " --json", d);
            const Run b =
                run("probe " + scenePath(scene) + at + " --gbuffer " + gb.string() + " --json", d);
            INFO(a.err << b.err);
            REQUIRE(a.status == 0);
            REQUIRE(b.status == 0);
            const nlohmann::json ja = nlohmann::json::parse(a.out);
            const nlohmann::json jb = nlohmann::json::parse(b.out);
            CHECK(ja["covered"] == jb["covered"]);
            CHECK(ja["post"] == jb["post"]);
            if (ja["covered"].get<bool>()) {
                CHECK(ja["lighting"] == jb["lighting"]);
                for (const char* k : {"material", "depth", "shadingNormal", "albedo"}) {
                    CHECK(ja["gbuffer"][k] == jb["gbuffer"][k]);
                }
                CHECK(jb["gbuffer"]["positionSource"] == "stored");
            }
        }
    }
    // The pixel must lie inside the G-buffer.
    const Run out =
        run("probe " + scenePath("night") + " 160 0 --gbuffer " + (d / "render.exr").string(), d);
    CHECK(out.status == 2);
    CHECK(out.err == "sandref: error: probe: pixel (160, 0) is outside the 160x90 image\n");
    // The G-buffer options mean nothing without --gbuffer: refused, not ignored.
    for (const char* opt :
         {"--flip-y", "--normal-encoding unorm", "--position stored", "--map windowDepth=depth"}) {
        INFO(opt);
        const Run r = run("probe " + scenePath("night") + " 10 10 " + opt + kSize, d);
        CHECK(r.status == 2);
        CHECK(r.out.empty());
        CHECK(lines(r.err) == 1);
        CHECK(r.err.find("requires --gbuffer") != std::string::npos);
    }
}

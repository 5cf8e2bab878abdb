// `sandref probe` (docs/probe.md): --like takes a render's settings from its EXR header, the
// channels equal the EXR's bit for bit in every mode (supersampled, double, truth), --test
// shows a GPU frame's values beside them, the texture lookups are explained texel by texel,
// and every option probe offers is honoured.
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <set>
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
using nlohmann::json;

namespace {

const std::string kSmall = " --width 160 --height 90";

using Exr = sandref::test::OiioImage;

// The line of `text` that starts with `start` (without its line end), or "".
std::string lineStartingWith(const std::string& text, const std::string& start) {
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
        if (line.rfind(start, 0) == 0) {
            return line;
        }
    }
    return "";
}

// The words of `line`, split at spaces.
std::vector<std::string> words(const std::string& line) {
    std::istringstream in(line);
    std::vector<std::string> w;
    for (std::string s; in >> s;) {
        w.push_back(s);
    }
    return w;
}

json probe(const std::string& args, const fs::path& d, const std::string& prefix = "") {
    const Run r = run("probe " + args + " --json", d, prefix);
    INFO(args << "\n" << r.err);
    REQUIRE(r.status == 0);
    return json::parse(r.out);
}

// Every channel the probe reports equals the EXR's value at (x, y), bit for bit, and the EXR
// has no channel the probe leaves out.
void channelsMatch(const json& j, const Exr& e, int x, int y) {
    const json& ch = j.at("channels");
    CHECK(ch.size() == static_cast<std::size_t>(e.spec.nchannels));
    for (int c = 0; c < e.spec.nchannels; ++c) {
        const std::string& name = e.spec.channel_name(c);
        INFO("channel " << name << " at " << x << "," << y);
        REQUIRE(ch.contains(name));
        CHECK(static_cast<float>(ch.at(name).get<double>()) == e.at(x, y, name));
    }
}

// The report without what names the scene's origin (its file, the --like file and mode).
json withoutOrigin(json j) {
    j.erase("scene");
    j.erase("like");
    j.erase("mode");
    return j;
}

} // namespace

TEST_CASE("probe --like: the header's settings give the same values as the scene and its flags",
          "[cli][probe]") {
    const fs::path d = tempDir("probe-like");
    const std::string flags = kSmall + " --sampling nearestLod0 --set materials.sand.rim.power=5.5";
    const fs::path ref = d / "ref.exr";
    REQUIRE(
        run("render " + kSource + "/scenes/dunes.json" + flags + " -o " + ref.string() + " --quiet",
            d)
            .status == 0);
    const Exr e(ref);
    for (const auto& [x, y] : {std::pair{80, 60}, {81, 61}, {3, 2}, {159, 89}}) {
        const json a =
            probe("--like " + ref.string() + " " + std::to_string(x) + " " + std::to_string(y), d);
        const json b = probe(kSource + "/scenes/dunes.json" + flags + " " + std::to_string(x) +
                                 " " + std::to_string(y),
                             d);
        CHECK(a.at("like") == ref.string());
        CHECK(a.at("mode") == "match");
        CHECK(withoutOrigin(a) == withoutOrigin(b)); // every number, exactly
        channelsMatch(a, e, x, y);
    }
    // The scene file as well: the header wins, and a setting it differs in is named.
    const Run both =
        run("probe " + kSource + "/scenes/dunes.json --like " + ref.string() + " 80 60 --json", d);
    REQUIRE(both.status == 0);
    CHECK(both.err.find("sandref: warning: ") == 0);
    CHECK(lines(both.err) == 1);
    for (const char* key :
         {"render.width", "render.height", "render.sampling", "materials.sand.rim.power"}) {
        CHECK(both.err.find(key) != std::string::npos);
    }
    CHECK(both.err.find("materials.sand.rim.strength") == std::string::npos);
    CHECK(withoutOrigin(json::parse(both.out)) ==
          withoutOrigin(probe("--like " + ref.string() + " 80 60", d)));
    // A header without settings, a missing file: exit 2, one line naming the file.
    for (const std::string& bad : {(d / "none.exr").string(), (d / "stdout.txt").string()}) {
        const Run r = run("probe --like " + bad + " 3 3", d);
        CHECK(r.status == 2);
        CHECK(lines(r.err) == 1);
        CHECK(r.err.find(bad) != std::string::npos);
    }
    const Run noScene = run("probe 3 3", d);
    CHECK(noScene.status == 2);
    CHECK(noScene.err == "sandref: error: probe: give a scene file or --like REF.exr\n");
}

TEST_CASE("probe --like: the scene's files are found from the render's folder or the scene",
          "[cli][probe]") {
    const fs::path d = tempDir("probe-like-paths");
    // pillar.json names meshes/pillar.obj relative to itself; rendered from the source folder
    // as scenes/pillar.json, the header holds that name.
    const fs::path ref = d / "pillar.exr";
    REQUIRE(run("render scenes/pillar.json" + kSmall + " -o " + ref.string() + " --quiet", d,
                "cd " + kSource + " &&")
                .status == 0);
    const Exr e(ref);
    const json j = probe("--like " + ref.string() + " 80 45", d, "cd " + kSource + " &&");
    CHECK(j.at("covered").get<bool>());
    channelsMatch(j, e, 80, 45);
    // From the EXR's folder, with no copy of the scene's folder there: not found, exit 2, the
    // folders tried named.
    const Run lost = run("probe --like pillar.exr 80 45", d, "cd " + d.string() + " &&");
    CHECK(lost.status == 2);
    CHECK(lines(lost.err) == 1);
    CHECK(lost.err.rfind("sandref: error: pillar.exr: --like: the files its scene names are not "
                         "found relative to 'scenes', ",
                         0) == 0);
    CHECK(lost.err.find("meshes/pillar.obj") != std::string::npos);
    // The scene given too: its folder resolves them.
    const json k = probe(kSource + "/scenes/pillar.json --like pillar.exr 80 45", d,
                         "cd " + d.string() + " &&");
    channelsMatch(k, e, 80, 45);
    // A copy of the scene's folder beside the EXR: found there.
    fs::create_directories(d / "scenes" / "meshes");
    fs::copy_file(kSource + "/scenes/meshes/pillar.obj", d / "scenes" / "meshes" / "pillar.obj");
    const json l = probe("--like pillar.exr 80 45", d, "cd " + d.string() + " &&");
    channelsMatch(l, e, 80, 45);
}

TEST_CASE("probe: supersampled, double and truth renders are probed at their own settings",
          "[cli][probe]") {
    const fs::path d = tempDir("probe-modes");
    const std::string dunes = kSource + "/scenes/dunes.json" + kSmall;
    struct Mode {
        std::string flags, mode, computed;
    };
    // --truth (256 samples, double, box), as the converged reference.
    const Mode modes[] = {{" --spp 4", "custom", "window"},
                          {" --precision double", "custom", "window"},
                          {" --spp 4 --set render.pixelFilter.type=gaussian", "custom", "window"},
                          {" --truth", "truth", "window"}};
    for (const Mode& m : modes) {
        INFO(m.flags);
        const fs::path ref = d / "ref.exr";
        REQUIRE(run("render " + dunes + m.flags + " -o " + ref.string() + " --quiet", d).status ==
                0);
        const Exr e(ref);
        for (const auto& [x, y] : {std::pair{80, 60}, {41, 77}}) {
            const json a = probe(
                "--like " + ref.string() + " " + std::to_string(x) + " " + std::to_string(y), d);
            CHECK(a.at("mode") == m.mode);
            CHECK(a.at("view").at("computed") == m.computed);
            channelsMatch(a, e, x, y);
            if (m.flags == " --truth") {
                CHECK(a.at("view").at("samplesPerPixel") == 256);
                CHECK(a.at("view").at("precision") == "double");
                const json b =
                    probe(dunes + m.flags + " " + std::to_string(x) + " " + std::to_string(y), d);
                CHECK(withoutOrigin(a) == withoutOrigin(b));
            }
        }
    }
}

TEST_CASE("probe --test: the GPU frame's values beside sandref's, with the differences",
          "[cli][probe]") {
    const fs::path d = tempDir("probe-test");
    const fs::path ref = d / "ref.exr";
    REQUIRE(run("render " + kSource + "/scenes/dunes.json" + kSmall + " -o " + ref.string() +
                    " --quiet",
                d)
                .status == 0);
    Exr e(ref);
    const int x = 80, y = 60;
    const float rim = e.at(x, y, "rim.G");
    const float altered = rim + 0.001f;
    {
        Exr t = e;
        const int c = t.spec.channelindex("rim.G");
        t.px[(static_cast<std::size_t>(y) * t.spec.width + x) * t.spec.nchannels + c] = altered;
        t.write(d / "gpu.exr");
        // The same with the channel under an engine's name.
        t.spec.channelnames[static_cast<std::size_t>(c)] = "RimGreen";
        t.write(d / "gpu-named.exr");
    }
    const json j = probe("--like " + ref.string() + " 80 60 --test " + (d / "gpu.exr").string(), d);
    const json& c = j.at("comparison");
    CHECK(c.at("channels").size() == static_cast<std::size_t>(e.spec.nchannels));
    CHECK(c.at("beyondRow") == 1);
    CHECK(c.at("notInTest").empty());
    CHECK(c.at("notInSandref").empty());
    for (const json& r : c.at("channels")) {
        INFO(r.dump());
        if (r.at("channel") == "rim.G") {
            CHECK(static_cast<float>(r.at("sandref").get<double>()) == rim);
            CHECK(static_cast<float>(r.at("test").get<double>()) == altered);
            CHECK(r.at("difference").get<double>() ==
                  static_cast<double>(altered) - static_cast<double>(rim));
            CHECK(r.at("row") == "strict");
            CHECK(r.at("tolerance").get<double>() ==
                  1e-5 + 1e-4 * std::fabs(static_cast<double>(rim)));
            CHECK_FALSE(r.at("within").get<bool>());
            CHECK_FALSE(r.at("withinStrict").get<bool>());
            CHECK_FALSE(r.at("withinLoose").get<bool>()); // 0.001 > 1e-4 + 2e-3 |rim| here
        } else {
            CHECK(r.at("difference").get<double>() == 0.0);
            CHECK(r.at("within").get<bool>());
        }
        // glint is judged by the loose row; the beauty of a sand pixel with glint too.
        if (r.at("channel") == "glint.R" || r.at("channel") == "R") {
            CHECK(r.at("row") == "loose");
        }
    }
    REQUIRE(rim + 0.001f > rim);
    // Renamed channel and --map; the text form is a table with the verdict.
    const json m = probe("--like " + ref.string() + " 80 60 --test " +
                             (d / "gpu-named.exr").string() + " --map RimGreen=rim.G",
                         d);
    CHECK(m.at("comparison").at("beyondRow") == 1);
    bool found = false;
    for (const json& r : m.at("comparison").at("channels")) {
        if (r.at("channel") == "rim.G") {
            found = true;
            CHECK(r.at("testChannel") == "RimGreen");
        }
    }
    CHECK(found);
    const Run unmapped =
        run("probe --like " + ref.string() + " 80 60 --test " + (d / "gpu-named.exr").string(), d);
    REQUIRE(unmapped.status == 0);
    CHECK(unmapped.out.find("notInTest: [\"rim.G\"]") != std::string::npos);
    CHECK(unmapped.out.find("notInSandref: [\"RimGreen\"]") != std::string::npos);
    const Run text =
        run("probe --like " + ref.string() + " 80 60 --test " + (d / "gpu.exr").string(), d);
    // The text table's row: rim.G, the two values and their difference, the row, "NO".
    const std::vector<std::string> row = words(lineStartingWith(text.out, "  rim.G "));
    REQUIRE(row.size() == 6);
    CHECK(row[4] == "strict");
    CHECK(row[5] == "NO");
    // A --map naming a channel the test lacks: exit 2.
    const Run bad = run("probe --like " + ref.string() + " 80 60 --test " +
                            (d / "gpu.exr").string() + " --map Nope=rim.G",
                        d);
    CHECK(bad.status == 2);
    CHECK(bad.err == "sandref: error: " + (d / "gpu.exr").string() +
                         ": --map names channel 'Nope', which the test image does not have\n");
    // With --gbuffer: the relit frame's values beside the test's.
    const json g = probe("--like " + ref.string() + " 80 60 --gbuffer " + ref.string() +
                             " --test " + (d / "gpu.exr").string(),
                         d);
    CHECK(g.at("comparison").at("beyondRow") == 1);
}

TEST_CASE("probe: nearest lookups name their texel and its distance to the edge", "[cli][probe]") {
    const fs::path d = tempDir("probe-nearest");
    // Glitter nearest (raster spec §4.7: i = floor(u W), wrapped), the other maps nearest-lod0
    // (i = min(floor(frac(u) W), W - 1)).
    const std::string scene = kSource + "/scenes/all-layers.json" + kSmall +
                              " --set render.compose.bloom.enabled=false"
                              " --set materials.sand.glitter.sampler.filter=nearest"
                              " --set materials.sand.detail.sampler.filter=nearestLod0"
                              " --set materials.sand.sparkleMap.sampler.filter=nearestLod0";
    const json j = probe(scene + " 70 60", d);
    const json& lookups = j.at("lookups");
    std::set<std::string> maps;
    for (const json& l : lookups) {
        const std::string map = l.at("map").get<std::string>();
        maps.insert(map);
        INFO(map);
        const bool plain = l.at("sampler").at("filter") == "nearest";
        CHECK(l.at("sampler").at("filter") == (map == "glitter" ? "nearest" : "nearestLod0"));
        const int w = l.at("probes")[0].at("levels")[0].at("size")[0].get<int>();
        const int h = l.at("probes")[0].at("levels")[0].at("size")[1].get<int>();
        const float u = static_cast<float>(l.at("uv")[0].get<double>());
        const float v = static_cast<float>(l.at("uv")[1].get<double>());
        // The sampler's float arithmetic, by hand.
        const float xu =
            plain ? u * static_cast<float>(w) : (u - std::floor(u)) * static_cast<float>(w);
        const float yv =
            plain ? v * static_cast<float>(h) : (v - std::floor(v)) * static_cast<float>(h);
        const auto wrap = [](int i, int n) { return ((i % n) + n) % n; };
        const int i = plain ? wrap(static_cast<int>(std::floor(xu)), w)
                            : std::min(static_cast<int>(std::floor(xu)), w - 1);
        const int jj = plain ? wrap(static_cast<int>(std::floor(yv)), h)
                             : std::min(static_cast<int>(std::floor(yv)), h - 1);
        const json& texel = l.at("probes")[0].at("levels")[0].at("texels")[0];
        CHECK(texel.at("i") == i);
        CHECK(texel.at("j") == jj);
        CHECK(texel.at("index") == static_cast<std::int64_t>(jj) * w + i);
        const auto edge = [](float c) {
            const float f = c - std::floor(c);
            return std::min(f, 1.0f - f);
        };
        CHECK(static_cast<float>(l.at("edgeDistance")[0].get<double>()) == edge(xu));
        CHECK(static_cast<float>(l.at("edgeDistance")[1].get<double>()) == edge(yv));
        CHECK(static_cast<float>(l.at("nearestEdge").get<double>()) ==
              std::min(edge(xu), edge(yv)));
        CHECK(l.at("note").get<std::string>().find("texel from its edge") != std::string::npos);
        // One texel: its value is the lookup's, its stored codes decode to it.
        CHECK(l.at("probes").size() == 1);
        CHECK(texel.at("decoded") == l.at("value"));
    }
    CHECK(maps == std::set<std::string>{"glitter", "wavy", "small", "sparkle"});
}

TEST_CASE("probe: the traced lookups give the values of the rendered EXR, bit for bit",
          "[cli][probe]") {
    const fs::path d = tempDir("probe-lookups");
    // Trilinear and anisotropic (perMap), at float and double precision; a sparkle tile of 3 m,
    // so that the lookup's 1 / tile is not exact.
    for (const std::string& flags : {std::string(""), std::string(" --precision double")}) {
        const std::string scene = kSource + "/scenes/all-layers.json" + kSmall +
                                  " --set render.compose.bloom.enabled=false"
                                  " --set materials.sand.sparkleMap.tile=3" +
                                  flags;
        const fs::path exr = d / "ref.exr";
        REQUIRE(run("render " + scene + " -o " + exr.string() + " --quiet", d).status == 0);
        const Exr e(exr);
        int anisotropic = 0, blended = 0;
        for (const auto& [x, y] : {std::pair{70, 60}, {20, 85}, {121, 50}, {90, 40}}) {
            const json j = probe(
                "--like " + exr.string() + " " + std::to_string(x) + " " + std::to_string(y), d);
            channelsMatch(j, e, x, y);
            if (!j.at("covered").get<bool>()) {
                continue;
            }
            bool sparkle = false;
            for (const json& l : j.at("lookups")) {
                anisotropic += l.at("probeCount").get<int>() > 1 ? 1 : 0;
                blended += l.at("levelWeight").get<double>() > 0.0 ? 1 : 0;
                if (l.at("map") == "sparkle") {
                    sparkle = true;
                    // sparkleValue is the lookup's red channel (rounded to float in double).
                    CHECK(static_cast<float>(l.at("value")[0].get<double>()) ==
                          e.at(x, y, "sparkleValue"));
                }
            }
            CHECK(sparkle);
        }
        CHECK(anisotropic > 0);
        CHECK(blended > 0);
    }
}

TEST_CASE("probe: every option offered is honoured", "[cli][probe]") {
    const fs::path d = tempDir("probe-options");
    const Run help = run("probe --help", d);
    REQUIRE(help.status == 0);
    // The options the help lists (a G-buffer import option is marked as needing --gbuffer:
    // relight's own tests exercise those, through the same code).
    std::set<std::string> offered;
    // Lines "  [-x,]--name ...": plain scanning (<regex> trips a false -Wmaybe-uninitialized in
    // GCC 12's sanitizer builds).
    std::istringstream lines(help.out);
    for (std::string line; std::getline(lines, line);) {
        std::size_t i = line.find_first_not_of(' ');
        if (i == 0 || i == std::string::npos) {
            continue;
        }
        if (line.size() > i + 2 && line[i] == '-' && line[i + 1] != '-' && line[i + 2] == ',') {
            i += 3;
        }
        if (line.compare(i, 2, "--") != 0) {
            continue;
        }
        std::size_t e = i + 2;
        while (e < line.size() &&
               (std::islower(static_cast<unsigned char>(line[e])) != 0 ||
                std::isdigit(static_cast<unsigned char>(line[e])) != 0 || line[e] == '-')) {
            ++e;
        }
        if (e > i + 2 && line.find("Needs: --gbuffer") == std::string::npos) {
            offered.insert(line.substr(i, e - i));
        }
    }
    const std::string scene =
        kSource + "/scenes/dunes.json --set render.width=32 --set render.height=18";
    const fs::path ref = d / "ref.exr";
    REQUIRE(run("render " + scene + " -o " + ref.string() + " --quiet", d).status == 0);
    // Each option with a value that changes nothing, or with its effect checked.
    const std::vector<std::pair<std::string, std::string>> uses = {
        {"--help", ""},
        {"--set", " --set materials.sand.rim.power=5.5"},
        {"--width", " --width 32"},
        {"--height", " --height 18"},
        {"--tile", " --tile 8"},
        {"--spp", " --spp 4"},
        {"--precision", " --precision double"},
        {"--truth", " --truth --spp 2"},
        {"--sampling", " --sampling trilinear"},
        {"--no-post", " --no-post"},
        {"--max-memory", " --max-memory 8G"},
        {"--threads", " --threads 1"},
        {"--simd", " --simd SCALAR"},
        {"--json", ""},
        {"--like", " --like " + ref.string()},
        {"--test", " --test " + ref.string()},
        {"--map", " --test " + ref.string() + " --map R=R"},
        {"--test-map", " --test " + ref.string() + " --test-map R=R"},
        {"--gbuffer", " --gbuffer " + ref.string()},
    };
    std::set<std::string> exercised;
    const json base = probe(scene + " 16 12", d);
    for (const auto& [name, use] : uses) {
        exercised.insert(name);
        if (name == "--help") {
            continue;
        }
        INFO(name);
        const json j = probe(scene + use + " 16 12", d);
        CHECK(j.at("covered").get<bool>());
        if (name == "--spp" || name == "--truth") {
            CHECK(j.at("view").at("samplesPerPixel") == (name == "--spp" ? 4 : 2));
        } else if (name == "--precision") {
            CHECK(j.at("view").at("precision") == "double");
        } else if (name == "--sampling") {
            for (const json& l : j.at("lookups")) {
                CHECK(l.at("sampler").at("filter") == "trilinear");
                CHECK(l.at("sampler").at("maxAniso") == 1);
            }
        } else if (name == "--no-post") {
            CHECK(j.at("post").at("mode") == "copy");
        } else if (name == "--set") {
            CHECK(j.at("channels").at("rim.R") != base.at("channels").at("rim.R"));
        } else if (name == "--test" || name == "--map" || name == "--test-map") {
            CHECK(j.at("comparison").at("beyondRow") == 0);
        } else if (name != "--gbuffer" && name != "--like") {
            CHECK(j.at("channels") == base.at("channels")); // the same pixel, the same values
        }
    }
    CHECK(offered == exercised);
}

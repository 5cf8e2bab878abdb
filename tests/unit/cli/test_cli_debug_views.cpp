// `sandref render --debug-view NAME` and render.debugViews end to end (docs/debug-views.md):
// one PNG per view beside the PNG output, the frame's size, written with the other outputs;
// an unknown name is one line naming its place and the valid names, exit 2, nothing written;
// the frame's own PNG is the same bytes with views as without.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "support/cli.h"

namespace fs = std::filesystem;
using namespace sandref::test;

namespace {

const std::string kDunes = kSource + "/scenes/dunes.json";
const std::string kSize = " --width 160 --height 90 ";

// Width and height from a PNG's IHDR chunk (bytes 16..23, big-endian), or 0, 0.
std::pair<std::uint32_t, std::uint32_t> pngSize(const fs::path& p) {
    const std::string b = slurp(p);
    if (b.size() < 24 || b.compare(1, 3, "PNG") != 0 || b.compare(12, 4, "IHDR") != 0) {
        return {0, 0};
    }
    const auto be = [&](std::size_t o) {
        return static_cast<std::uint32_t>(static_cast<unsigned char>(b[o])) << 24 |
               static_cast<std::uint32_t>(static_cast<unsigned char>(b[o + 1])) << 16 |
               static_cast<std::uint32_t>(static_cast<unsigned char>(b[o + 2])) << 8 |
               static_cast<std::uint32_t>(static_cast<unsigned char>(b[o + 3]));
    };
    return {be(16), be(20)};
}

} // namespace

TEST_CASE("cli debug views: one PNG per view beside the PNG output, the frame's size",
          "[cli][debug-views]") {
    const fs::path d = tempDir("views");
    const Run r = run("render " + kDunes + kSize + "-q -o " + (d / "out.exr").string() +
                          " --debug-view roughness --debug-view lights-per-tile"
                          " --debug-view mip-level:wavy --debug-view glitter-texel",
                      d);
    REQUIRE(r.status == 0);
    CHECK(r.err.empty());
    CHECK(listFolder(d) ==
          std::vector<std::string>{"out.debug-glitter-texel.png", "out.debug-lights-per-tile.png",
                                   "out.debug-mip-level-wavy.png", "out.debug-roughness.png",
                                   "out.exr", "out.png"});
    for (const char* v : {"glitter-texel", "lights-per-tile", "mip-level-wavy", "roughness"}) {
        INFO(v);
        CHECK(pngSize(d / ("out.debug-" + std::string(v) + ".png")) ==
              std::pair<std::uint32_t, std::uint32_t>{160, 90});
    }
    // The frame's PNG is the same bytes as a render without views.
    const fs::path e = tempDir("views-none");
    REQUIRE(run("render " + kDunes + kSize + "-q -o " + (e / "out.exr").string(), e).status == 0);
    CHECK(listFolder(e) == std::vector<std::string>{"out.exr", "out.png"});
    CHECK(slurp(e / "out.png") == slurp(d / "out.png"));
}

TEST_CASE("cli debug views: an unknown view is refused with the valid names, nothing written",
          "[cli][debug-views]") {
    const fs::path d = tempDir("views-bad");
    const Run r = run("render " + kDunes + kSize + "-o " + (d / "out.exr").string() +
                          " --debug-view glint --debug-view mip-levle",
                      d);
    CHECK(r.status == 2);
    CHECK(lines(r.err) == 1);
    CHECK(r.err.rfind("sandref: error: --debug-view: render.debugViews[1]: unknown debug view "
                      "'mip-levle' (valid: Z, N, albedo, ",
                      0) == 0);
    CHECK(r.err.find("mip-level[:glitter|wavy|small|sparkle|albedo]") != std::string::npos);
    CHECK(r.err.find("lights-per-tile)") != std::string::npos);
    CHECK(listFolder(d).empty());

    // The scene key: file, line and JSON path.
    std::ofstream(d / "s.json") << "{ \"format\": \"sandref-scene\", \"version\": 1,\n"
                                   "  \"render\": { \"debugViews\": [\"glint\",\n"
                                   "                              \"texel\"] },\n"
                                   "  \"materials\": { \"sand\": {} },\n"
                                   "  \"meshes\": [ { \"heightField\": {}, \"material\": \"sand\" "
                                   "} ] }\n";
    const Run s =
        run("render " + (d / "s.json").string() + kSize + "-o " + (d / "out.exr").string(), d);
    CHECK(s.status == 2);
    CHECK(lines(s.err) == 1);
    CHECK(s.err.rfind("sandref: error: " + (d / "s.json").string() +
                          ":3: render.debugViews[1]: unknown debug view 'texel' (valid: Z, ",
                      0) == 0);
    // Listed twice, and not an array.
    const Run twice = run("render " + kDunes + kSize + "-o " + (d / "out.exr").string() +
                              " --set \"render.debugViews=[\\\"uv\\\",\\\"uv\\\"]\"",
                          d);
    CHECK(twice.status == 2);
    CHECK(twice.err.find("render.debugViews[1]: 'uv' listed twice") != std::string::npos);
    CHECK(listFolder(d) == std::vector<std::string>{"s.json"});
}

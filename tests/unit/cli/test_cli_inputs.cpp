// Input files of real-world shape through the whole tool: OBJ statements sandref does not read,
// texture files at the size limit, headers that ask for too much memory, and damaged PNG
// textures, each with its exact exit status and stderr (docs/reliability.md).
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "support/cli.h"

namespace fs = std::filesystem;
using namespace sandref::test;
using Json = nlohmann::json;

namespace {

const std::string kSize = " --width 160 --height 90";

// scenes/dunes.json with `edit` applied, written as `name` into `dir` (the files it names
// lie beside it).
fs::path dunesWith(const fs::path& dir, const std::string& name, const Json& edit) {
    Json j = Json::parse(slurp(kSource + "/scenes/dunes.json"), nullptr, true,
                         /*ignore_comments=*/true);
    j.merge_patch(edit);
    const fs::path out = dir / name;
    std::ofstream(out) << j.dump(1);
    return out;
}

void writePng(const fs::path& path, int w, int h, int channels) {
    std::vector<std::uint8_t> px(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) *
                                     static_cast<std::size_t>(channels),
                                 128);
    auto out = OIIO::ImageOutput::create(path.string());
    REQUIRE(out);
    REQUIRE(out->open(path.string(), OIIO::ImageSpec(w, h, channels, OIIO::TypeDesc::UINT8)));
    REQUIRE(out->write_image(OIIO::TypeDesc::UINT8, px.data()));
    REQUIRE(out->close());
}

void writeBytes(const fs::path& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary) << bytes;
}

} // namespace

TEST_CASE("cli: OBJ statements sandref does not read are skipped, counted, one warning",
          "[cli][bad-input]") {
    const fs::path d = tempDir("obj-skipped");
    // The statements of tinyobjloader's skin-weight.obj and of CAD exporters, and a tag line
    // that tinyobjloader would read into 24 576 values.
    writeBytes(d / "m.obj", "v -50 0 -50\nv 50 0 -50\nv 0 0 50\n"
                            "vw 0 0 1.0\nvw 1 0 1.0\n"
                            "cstype bspline\ndeg 3\nmg 1 0.5\nbevel off\nlod 2\nusemap tex\n"
                            "maplib lib.map\ntrace_obj t.obj\nshadow_obj s.obj\n"
                            "t crease 8192/8192/8192\nwhatever 1 2 3\n"
                            "f 1 2 3\nvw 2 0 1.0\n");
    const fs::path scene = dunesWith(
        d, "s.json", Json::parse(R"({"meshes": [{"material": "sand", "obj": "m.obj"}]})"));
    const std::string counts = d.string() + "/m.obj: vw 3 (first at line 4), cstype 1 (line 6), "
                                            "deg 1 (line 7), mg 1 (line 8), bevel 1 (line 9), "
                                            "lod 1 (line 10), usemap 1 (line 11), maplib 1 (line "
                                            "12), trace_obj 1 (line 13), shadow_obj 1 (line 14), "
                                            "t 1 (line 15), whatever 1 (line 16)";
    const Run r = run("render " + scene.string() + kSize + " -o " + (d / "o.exr").string(), d);
    CHECK(r.status == 0);
    CHECK(r.err ==
          "sandref: warning: skipped OBJ statements sandref does not read: " + counts + "\n");
    const Run q = run("render " + scene.string() + kSize + " -q -o " + (d / "q.exr").string(), d);
    CHECK(q.status == 0);
    CHECK(q.err.empty());
    const Run s =
        run("render " + scene.string() + kSize + " -q --stats -o " + (d / "s.exr").string(), d);
    CHECK(s.status == 0);
    CHECK(s.err.find("\nobj statements skipped: " + counts + "\n") != std::string::npos);

    // Malformed data sandref reads stays an error with its line.
    writeBytes(d / "m.obj", "v 0 0 0\nvw 0 0 1\nv 1 0 0\nv 0 0 nan\nf 1 2 3\n");
    const Run bad = run("render " + scene.string() + kSize + " -o " + (d / "b.exr").string(), d);
    CHECK(bad.status == 2);
    CHECK(bad.err ==
          "sandref: error: " + d.string() + "/m.obj:4: vertex: non-finite value 'nan'\n");
    CHECK(!fs::exists(d / "b.exr"));
}

TEST_CASE("cli: 16384-wide RGB albedo and glitter PNGs render; only --max-memory refuses",
          "[cli][textures]") {
    const fs::path d = tempDir("wide-textures");
    writePng(d / "wide.png", 16384, 16, 3);
    const fs::path scene = dunesWith(d, "s.json", Json::parse(R"({"materials": {"sand": {
        "albedoTexture": {"path": "wide.png"},
        "glitter": {"file": {"path": "wide.png"}}}}})"));
    const Run r = run("render " + scene.string() + kSize + " -q -o " + (d / "o.exr").string(), d);
    CHECK(r.status == 0);
    CHECK(r.err.empty());
    CHECK(fs::exists(d / "o.exr"));
}

TEST_CASE("cli: the memory preflight names the texture whose header asks for the memory",
          "[cli][bad-input]") {
    const fs::path d = tempDir("texture-memory");
    writePng(d / "t.png", 4, 4, 3);
    std::string png = slurp(d / "t.png");
    // IHDR's width and height (bytes 16-23) become 100000 x 100000 and its CRC (bytes 29-32,
    // over the type and data, bytes 12-28) is computed again: a header that asks for 49.7 GiB.
    const auto be = [](std::uint32_t v, std::string& s, std::size_t at) {
        for (int k = 0; k < 4; ++k) {
            s[at + static_cast<std::size_t>(k)] = static_cast<char>((v >> (24 - 8 * k)) & 0xFF);
        }
    };
    be(100000, png, 16);
    be(100000, png, 20);
    std::uint32_t c = 0xFFFFFFFFu;
    for (std::size_t k = 12; k < 12 + 4 + 13; ++k) {
        c ^= static_cast<unsigned char>(png[k]);
        for (int b = 0; b < 8; ++b) {
            c = (c & 1u) != 0 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
        }
    }
    be(c ^ 0xFFFFFFFFu, png, 29);
    writeBytes(d / "huge.png", png);
    const fs::path scene = dunesWith(d, "s.json", Json::parse(R"({"materials": {"sand": {
        "albedoTexture": {"path": "huge.png"}}}})"));
    const Run r = run(
        "render " + scene.string() + kSize + " --max-memory 1G -o " + (d / "o.exr").string(), d);
    CHECK(r.status == 2);
    CHECK(lines(r.err) == 1);
    const std::string start = "sandref: error: " + (d / "huge.png").string() +
                              ": the texture's header asks for 100000x100000 texels, about "
                              "49.7 GiB; " +
                              scene.string() + ": the render needs about ";
    CHECK(r.err.rfind(start, 0) == 0);
    CHECK(r.err.find("more than the memory limit 1.0 GiB (--max-memory 1G)\n") !=
          std::string::npos);
    CHECK(!fs::exists(d / "o.exr"));
    // Within the limit the loader's own side limit refuses it, naming it too.
    const Run big = run(
        "render " + scene.string() + kSize + " --max-memory 1T -o " + (d / "o.exr").string(), d);
    CHECK(big.status == 2);
    CHECK(big.err == "sandref: error: " + (d / "huge.png").string() +
                         ": cannot read texture: size 100000x100000 exceeds 16384 texels on a "
                         "side\n");
}

TEST_CASE("cli: damaged PNG textures give sandref's one line, never libpng's own",
          "[cli][bad-input]") {
    const fs::path d = tempDir("png-lines");
    writePng(d / "t.png", 4, 4, 3);
    const std::string png = slurp(d / "t.png");
    std::string crc = png;
    crc[29] ^= 0x21; // IHDR's CRC
    writeBytes(d / "crc.png", crc);
    writeBytes(d / "head.png", png.substr(0, 8 + 25)); // signature and IHDR only
    writeBytes(d / "cut.png", png.substr(0, png.size() / 2));
    const auto scene = [&](const std::string& slot, const std::string& name) {
        const Json edit =
            slot == "albedoTexture"
                ? Json{{"materials", {{"sand", {{slot, {{"path", name}}}}}}}}
                : Json{{"materials", {{"sand", {{"glitter", {{"file", {{"path", name}}}}}}}}}};
        return dunesWith(d, "s.json", edit).string();
    };
    for (const char* name : {"crc.png", "head.png", "cut.png"}) {
        for (const char* slot : {"albedoTexture", "glitter"}) {
            INFO(name << " as " << slot);
            const Run r =
                run("render " + scene(slot, name) + kSize + " -o " + (d / "o.exr").string(), d);
            CHECK(r.status == 2);
            CHECK(lines(r.err) == 1);
            CHECK(r.err.rfind("sandref: error: " + (d / name).string() + ": cannot read texture: ",
                              0) == 0);
            CHECK(r.err.find("libpng") == std::string::npos);
            CHECK(!fs::exists(d / "o.exr"));
        }
    }
    const Run head =
        run("render " + scene("glitter", "head.png") + kSize + " -o " + (d / "o.exr").string(), d);
    CHECK(head.err == "sandref: error: " + (d / "head.png").string() +
                          ": cannot read texture: PNG file truncated: it ends before the IEND "
                          "chunk\n");
}

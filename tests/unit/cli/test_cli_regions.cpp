// `sandref render --region` and `sandref merge` end to end (docs/regions.md): the region's EXR
// windows and attributes, its pixels and PNG against the whole frame's, merges of two and four
// uneven parts against a one-process render (every channel's bits, the header, the PNG bytes),
// and every refusal's exit status and message, with nothing written.
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "support/cli.h"
#include "support/oiio_image.h"

namespace fs = std::filesystem;
using namespace sandref::test;

namespace {

// The all-layers scene (bloom of sigma 6 px) at 96x54 in 16 px tiles, 4 samples, double: the
// supersampled double pipeline with bloom, every output.
std::string scene() {
    return kSource + "/scenes/all-layers.json --width 96 --height 54 --tile 16 --spp 4 " +
           "--precision double -q";
}

Run render(const fs::path& d, const std::string& name, const std::string& extra = "") {
    return run("render " + scene() + " " + extra + " -o " + (d / (name + ".exr")).string(), d);
}

// Every header attribute OIIO reads, by name, as text.
std::map<std::string, std::string> attributes(const OIIO::ImageSpec& s) {
    std::map<std::string, std::string> a;
    for (const OIIO::ParamValue& p : s.extra_attribs) {
        a[p.name().string()] = OIIO::ImageSpec::metadata_val(p);
    }
    return a;
}

std::string attribute(const OIIO::ImageSpec& s, const std::string& name) {
    return s.get_string_attribute(name);
}

// The bits of every channel of `part` equal those of `full` at the same frame pixels.
bool samePixels(const OiioImage& full, const OiioImage& part) {
    if (full.spec.channelnames != part.spec.channelnames) {
        return false;
    }
    const std::size_t nc = static_cast<std::size_t>(full.spec.nchannels);
    for (int y = 0; y < part.spec.height; ++y) {
        const std::size_t fy = static_cast<std::size_t>(part.spec.y + y);
        const float* a = full.px.data() + (fy * static_cast<std::size_t>(full.spec.width) +
                                           static_cast<std::size_t>(part.spec.x)) *
                                              nc;
        const float* b = part.px.data() + static_cast<std::size_t>(y) *
                                              static_cast<std::size_t>(part.spec.width) * nc;
        if (std::memcmp(a, b, nc * static_cast<std::size_t>(part.spec.width) * sizeof(float)) !=
            0) {
            return false;
        }
    }
    return true;
}

// The full render of scene() into d/full.exr and d/full.png.
void renderFull(const fs::path& d) {
    const Run r = render(d, "full");
    INFO(r.err);
    REQUIRE(r.status == 0);
}

void renderParts(const fs::path& d, const std::vector<std::string>& regions) {
    for (std::size_t i = 0; i < regions.size(); ++i) {
        const Run r = render(d, "p" + std::to_string(i), "--region " + regions[i]);
        INFO(r.err);
        REQUIRE(r.status == 0);
    }
}

std::string partList(const fs::path& d, std::size_t n) {
    std::string s;
    for (std::size_t i = 0; i < n; ++i) {
        s += " " + (d / ("p" + std::to_string(i) + ".exr")).string();
    }
    return s;
}

} // namespace

TEST_CASE("regions: a region's EXR has the region as data window, the frame as display window",
          "[cli][regions]") {
    const fs::path d = tempDir("region-exr");
    renderFull(d);
    renderParts(d, {"7,5,41,33"});
    const OiioImage full(d / "full.exr"), part(d / "p0.exr");
    CHECK(part.spec.x == 7);
    CHECK(part.spec.y == 5);
    CHECK(part.spec.width == 34);
    CHECK(part.spec.height == 28);
    CHECK(part.spec.full_x == 0);
    CHECK(part.spec.full_y == 0);
    CHECK(part.spec.full_width == 96);
    CHECK(part.spec.full_height == 54);
    CHECK(attribute(part.spec, "sandref:region") == "7,5,41,33");
    CHECK(attribute(full.spec, "sandref:region").empty());
    const std::string key = attribute(full.spec, "sandref:renderKey");
    CHECK(key.size() == 64);
    CHECK(attribute(part.spec, "sandref:renderKey") == key);
    CHECK(full.spec.nchannels == 43);
    CHECK(samePixels(full, part));
    // The region's PNG holds its pixels: the whole frame's there.
    const OiioImage fullPng(d / "full.png"), partPng(d / "p0.png");
    REQUIRE(partPng.spec.width == 34);
    REQUIRE(partPng.spec.height == 28);
    for (int y = 0; y < 28; ++y) {
        for (int x = 0; x < 34; ++x) {
            for (const char* c : {"R", "G", "B"}) {
                REQUIRE(partPng.at(x, y, c) == fullPng.at(7 + x, 5 + y, c));
            }
        }
    }
}

TEST_CASE("regions: merged parts are the one-process render (channels, header, PNG bytes)",
          "[cli][regions]") {
    const fs::path d = tempDir("region-merge");
    renderFull(d);
    const OiioImage full(d / "full.exr");
    const std::vector<std::vector<std::string>> splits = {
        {"0,0,96,37", "0,37,96,54"}, {"0,0,33,21", "33,0,96,21", "0,21,50,54", "50,21,96,54"}};
    for (const auto& split : splits) {
        CAPTURE(split.size());
        renderParts(d, split);
        const fs::path exr = d / "merged.exr", png = d / "merged.png";
        const Run m = run(
            "merge -o " + exr.string() + " --png " + png.string() + partList(d, split.size()), d);
        INFO(m.err);
        REQUIRE(m.status == 0);
        const OiioImage merged(exr);
        CHECK(merged.spec.x == 0);
        CHECK(merged.spec.y == 0);
        CHECK(merged.spec.width == 96);
        CHECK(merged.spec.height == 54);
        CHECK(merged.spec.channelnames == full.spec.channelnames);
        CHECK(merged.px.size() == full.px.size());
        CHECK(std::memcmp(merged.px.data(), full.px.data(), full.px.size() * sizeof(float)) == 0);
        // The same header but for the render time.
        std::map<std::string, std::string> a = attributes(full.spec), b = attributes(merged.spec);
        CHECK(a.count("renderTimeSeconds") == 1);
        CHECK(a.count("sandref:renderKey") == 1);
        a.erase("renderTimeSeconds");
        b.erase("renderTimeSeconds");
        CHECK(a == b);
        // The PNG: the same file, byte for byte.
        CHECK(slurp(png) == slurp(d / "full.png"));
        fs::remove(exr);
        fs::remove(png);
        for (std::size_t i = 0; i < split.size(); ++i) {
            fs::remove(d / ("p" + std::to_string(i) + ".exr"));
            fs::remove(d / ("p" + std::to_string(i) + ".png"));
        }
    }
}

TEST_CASE("regions: merge refuses a missing, overlapping, foreign or non-region part",
          "[cli][regions][bad-input]") {
    const fs::path d = tempDir("region-refuse");
    renderFull(d);
    renderParts(d, {"0,0,33,21", "33,0,96,21", "0,21,50,54", "40,21,96,54", "50,21,96,54"});
    const Run other = render(d, "other", "--region 50,21,96,54 --set render.background=[0,0,0]");
    REQUIRE(other.status == 0);
    const fs::path out = d / "out.exr", png = d / "out.png";
    { std::ofstream(out) << "previous"; }
    const std::vector<std::string> before = listFolder(d);
    const std::string p = d.string() + "/p";
    const auto merge = [&](const std::string& parts, const std::string& extra = "") {
        const Run r = run("merge -o " + out.string() + " " + extra + parts, d);
        CHECK(r.status == 2);
        CHECK(lines(r.err) == 1);
        CHECK(slurp(out) == "previous"); // nothing written or clobbered
        CHECK(listFolder(d) == before);
        return r.err;
    };
    // Three of four parts: the first pixel no part holds, in row order.
    std::string e = merge(" " + p + "0.exr " + p + "1.exr " + p + "2.exr");
    CHECK(e.find("no part holds pixel (50, 21) (1518 pixels are missing)") != std::string::npos);
    // p3 (40,21)-(96,54) overlaps p2 (0,21)-(50,54).
    e = merge(partList(d, 4));
    CHECK(e.find(p + "3.exr: its region (40,21,96,54) overlaps the region (0,21,50,54) of " + p +
                 "2.exr in (40,21,50,54)") != std::string::npos);
    // Another scene's part.
    e = merge(" " + p + "0.exr " + p + "1.exr " + p + "2.exr " + (d / "other.exr").string());
    CHECK(e.find((d / "other.exr").string() + ": has sandref:renderKey ") != std::string::npos);
    CHECK(e.find(" but " + p + "0.exr has ") != std::string::npos);
    // A whole frame is not a region.
    e = merge(" " + (d / "full.exr").string());
    CHECK(e.find("full.exr: is not a sandref region (no sandref:region attribute") !=
          std::string::npos);
    // Parts rewritten (through OpenImageIO, keeping the header) with another frame size,
    // other channels, or a data window that is not the region the header names.
    const auto rewritten = [&](const std::string& name, const auto& change) {
        OiioImage img(d / "p1.exr");
        change(img.spec);
        const fs::path f = d / "edited" / (name + ".exr");
        fs::create_directories(f.parent_path());
        img.write(f);
        return f.string();
    };
    const std::string wide = rewritten("wide", [](OIIO::ImageSpec& s) { s.full_width = 100; });
    const std::string renamed =
        rewritten("renamed", [](OIIO::ImageSpec& s) { s.channelnames[0] = "Q"; });
    const std::string moved1 = rewritten("moved", [](OIIO::ImageSpec& s) { s.x = 34; });
    const std::vector<std::string> withEdits = listFolder(d);
    const auto mergeEdited = [&](const std::string& part) {
        const Run r = run("merge -o " + out.string() + " " + p + "0.exr " + part, d);
        CHECK(r.status == 2);
        CHECK(lines(r.err) == 1);
        CHECK(slurp(out) == "previous");
        CHECK(listFolder(d) == withEdits);
        return r.err;
    };
    CHECK(mergeEdited(wide).find(wide + ": is a region of a 100x54 frame but " + p +
                                 "0.exr of a 96x54 one") != std::string::npos);
    CHECK(mergeEdited(renamed).find(renamed + ": has other channels than " + p + "0.exr") !=
          std::string::npos);
    CHECK(mergeEdited(moved1).find(moved1 + ": is not a sandref region (its sandref:region "
                                            "'33,0,96,21' is not its data window (34,0,97,21)") !=
          std::string::npos);
    fs::remove_all(d / "edited");
    // --png needs each part's PNG.
    fs::rename(d / "p1.png", d / "p1.png.away");
    const std::vector<std::string> moved = listFolder(d);
    const Run r = run("merge -o " + out.string() + " --png " + png.string() + " " + p + "0.exr " +
                          p + "1.exr " + p + "2.exr " + p + "4.exr",
                      d);
    CHECK(r.status == 2);
    CHECK(r.err.find(p + "1.png: missing") != std::string::npos);
    CHECK(listFolder(d) == moved);
    CHECK_FALSE(fs::exists(png));
}

TEST_CASE("regions: --region outside the frame, empty or malformed exits 2 and writes nothing",
          "[cli][regions][bad-input]") {
    const fs::path d = tempDir("region-bad");
    for (const char* bad : {"0,0,97,10", "5,5,5,9", "1,2,3", "a,b,c,d", "-1,0,4,4"}) {
        CAPTURE(bad);
        const Run r = render(d, "bad", std::string("--region=") + bad);
        CHECK(r.status == 2);
        CHECK(lines(r.err) == 1);
        CHECK(r.err.find("--region") != std::string::npos);
        CHECK(listFolder(d).empty());
    }
    const Run r = render(d, "bad", "--region 0,0,97,10");
    CHECK(r.err.find("--region: 0,0,97,10 is not inside the 96x54 frame") != std::string::npos);
}

TEST_CASE("regions: diff compares a region only with the same region", "[cli][regions][diff]") {
    const fs::path d = tempDir("region-diff");
    renderFull(d);
    renderParts(d, {"7,5,41,33", "7,5,41,33"});
    const std::string full = (d / "full.exr").string(), p0 = (d / "p0.exr").string();
    const Run bad = run("diff " + full + " " + p0, d);
    CHECK(bad.status == 2);
    CHECK(lines(bad.err) == 1);
    CHECK(bad.err.find(p0 + ": holds pixels (7, 5)-(41, 33) of a 96x54 frame but the reference " +
                       full + " holds the whole 96x54 image") != std::string::npos);
    const Run same = run("diff " + p0 + " " + (d / "p1.exr").string(), d);
    INFO(same.out << same.err);
    CHECK(same.status == 0);
    // relight would take a region's G-buffer for a frame of its size: refused.
    const Run relight = run("relight " + p0 + " " + kSource + "/scenes/all-layers.json -o " +
                                (d / "relit.exr").string(),
                            d);
    CHECK(relight.status == 2);
    CHECK(relight.err.find(p0 + ": holds pixels (7, 5)-(41, 33) of a 96x54 frame; a G-buffer "
                                "must be the whole frame") != std::string::npos);
    CHECK_FALSE(fs::exists(d / "relit.exr"));
}

TEST_CASE("regions: probe --test reads a region's file at frame coordinates",
          "[cli][regions][probe]") {
    const fs::path d = tempDir("region-probe");
    renderFull(d);
    renderParts(d, {"7,5,41,33"});
    const std::string like = " --like " + (d / "full.exr").string() + " --json --test ";
    const Run a = run("probe" + like + (d / "full.exr").string() + " 20 11", d);
    const Run b = run("probe" + like + (d / "p0.exr").string() + " 20 11", d);
    INFO(a.err << b.err);
    REQUIRE(a.status == 0);
    REQUIRE(b.status == 0);
    // The region's file gives the whole frame's values at (20, 11): all 43 channels, each equal
    // to sandref's own.
    const nlohmann::json ja = nlohmann::json::parse(a.out), jb = nlohmann::json::parse(b.out);
    CHECK(jb["comparison"]["channels"].size() == 43);
    CHECK(jb["comparison"]["channels"] == ja["comparison"]["channels"]);
    CHECK(jb["comparison"]["beyondRow"] == 0);
    for (const auto& c : jb["comparison"]["channels"]) {
        CHECK(c["difference"] == 0.0);
    }
    const Run out = run("probe" + like + (d / "p0.exr").string() + " 6 11", d);
    CHECK(out.status == 2);
    CHECK(out.err.find("p0.exr: pixel (6, 11) is not in the pixels (7, 5)-(41, 33) this region "
                       "holds") != std::string::npos);
}

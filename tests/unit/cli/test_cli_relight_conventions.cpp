// `sandref relight` on foreign G-buffers: sandref's own EXR of a point-light scene (pillar)
// converted here into each depth, normal, row and naming convention relights within the
// replay rule when declared right, and fails the geometry check, with its figures and a hint
// naming the convention, when declared wrong (docs/relight.md, "Conventions", "The geometry
// check").
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <catch2/catch.hpp>

#include "relight_support.h"
#include "sandref/compare/agreement.h"
#include "sandref/image/image.h"
#include "sandref/scene/scene_loader.h"
#include "support/cli.h"

namespace fs = std::filesystem;
using namespace sandref;
using namespace sandref::test;
using namespace sandref::test::relightfiles;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

namespace {

// The foreign files are written once per run, from one render of pillar at 160x90.
struct Foreign {
    fs::path dir;
    fs::path render;
    Image image;
    double n = 0.0, f = 0.0; // the camera's near and far
};

const Foreign& foreign() {
    static const Foreign fo = [] {
        Foreign x;
        x.dir = tempDir("relight-conventions");
        x.render = renderSmall("pillar", x.dir);
        x.image = readImage(x.render.string());
        const Scene scene = loadScene(scenePath("pillar"));
        x.n = scene.camera.near;
        x.f = scene.camera.far;
        return x;
    }();
    return fo;
}

// The view depth of GL window depth d, in double (docs/gpu-porting.md §1).
double viewDepthOfWindow(double d, double n, double f) {
    return 2.0 * n * f / ((f + n) - (2.0 * d - 1.0) * (f - n));
}

// The render's G-buffer without P.* (the position then comes from the depth), its window
// depth replaced by `depth(Z)` of the view depth Z, 0 < Z, and the cleared value elsewhere.
fs::path withDepth(const std::string& file, const std::function<float(double)>& depth,
                   float cleared) {
    const Foreign& fo = foreign();
    const fs::path p = fo.dir / file;
    writeEdited(fo.image, p, [&](const std::string& c, std::vector<float>& v) {
        if (c.starts_with("P.")) {
            return std::string();
        }
        if (c == "windowDepth") {
            for (float& d : v) {
                d = d < 1.0f ? depth(viewDepthOfWindow(d, fo.n, fo.f)) : cleared;
            }
        }
        return c;
    });
    return p;
}

double signNotZero(double v) {
    return v >= 0.0 ? 1.0 : -1.0;
}

// The standard octahedral (u, v) in [-1, 1] of unit vector n (the octahedron's axis is z).
std::pair<double, double> octahedral(double x, double y, double z) {
    const double l1 = (std::abs(x) + std::abs(y)) + std::abs(z);
    double u = x / l1, v = y / l1;
    if (z < 0.0) {
        const double u0 = u;
        u = (1.0 - std::abs(v)) * signNotZero(u0);
        v = (1.0 - std::abs(u0)) * signNotZero(v);
    }
    return {u, v};
}

// The render's G-buffer with its normals in octahedral form (unorm: u * 0.5 + 0.5) in
// Nshade.X and Nshade.Y; Nshade.Z dropped, or kept as 0 (`keepZ`).
fs::path withOctahedral(const std::string& file, bool unorm, bool keepZ) {
    const Foreign& fo = foreign();
    const Image& img = fo.image;
    const int kx = img.channelIndex("Nshade.X"), ky = img.channelIndex("Nshade.Y"),
              kz = img.channelIndex("Nshade.Z");
    const std::size_t nc = img.channels.size();
    const fs::path p = fo.dir / file;
    writeEdited(img, p, [&](const std::string& c, std::vector<float>& v) {
        if (c == "Nshade.Z") {
            std::fill(v.begin(), v.end(), 0.0f);
            return keepZ ? c : std::string();
        }
        if (c == "Nshade.X" || c == "Nshade.Y") {
            for (std::size_t i = 0; i < v.size(); ++i) {
                const float* px = img.values.data() + i * nc;
                const double x = px[kx], y = px[ky], z = px[kz];
                if (x == 0.0 && y == 0.0 && z == 0.0) {
                    continue; // nothing drawn
                }
                const auto [u, w] = octahedral(x, y, z);
                const double e = c == "Nshade.X" ? u : w;
                v[i] = static_cast<float>(unorm ? e * 0.5 + 0.5 : e);
            }
        }
        return c;
    });
    return p;
}

// The relit file against the render: coverage identical, and no value of the beauty or of any
// layer beyond its replay row (compare/agreement.h).
void requireReplayAgreement(const fs::path& relit) {
    const Image ref = foreign().image;
    const Image test = readImage(relit.string());
    const compare::Agreement a = compare::measureAgreement(ref, test, compare::layerRules(ref));
    CHECK(a.coverageDiffers == 0);
    CHECK(a.coveredBoth > 5000u);
    REQUIRE(a.layers.size() >= 4u);
    for (const compare::LayerAgreement& l : a.layers) {
        INFO(relit.string() << " " << l.name << ": " << l.outliers << " of " << l.values
                            << " values beyond the row, max |d| " << l.maxAbs);
        CHECK(l.values > 0u);
        CHECK(l.outliers == 0u);
    }
}

// Relights `file` with `flags`: exit 0 and within the replay rule.
void requireRelit(const fs::path& file, const std::string& flags, const std::string& position) {
    const Foreign& fo = foreign();
    const fs::path out = fo.dir / (file.stem().string() + "-relit.exr");
    const Run r = relight(file, "pillar", out, flags, fo.dir);
    INFO(file.string() << " " << flags << ": " << r.err);
    REQUIRE(r.status == 0);
    CHECK_THAT(r.out, Contains("position " + position));
    CHECK_THAT(r.err, StartsWith("geometry check passed: coverage 14400 of 14400 pixels agree"));
    requireReplayAgreement(out);
    // The relit file's header holds the check's figures and the position's source.
    auto in = OIIO::ImageInput::open(out.string());
    REQUIRE(in);
    const OIIO::ImageSpec& spec = in->spec();
    CHECK(std::string(spec.get_string_attribute("sandref:geometryCheck")) + "\n" == r.err);
    CHECK(std::string(spec.get_string_attribute("sandref:gbufferPosition")) == position);
    CHECK(spec.get_float_attribute("sandref:geometryCoverageDiffer", -1.0f) == 0.0f);
    const float pmax = spec.get_float_attribute("sandref:geometryPositionMaxM", -1.0f);
    CHECK(pmax >= 0.0f);
    CHECK(pmax < 0.05f);
    in->close();
}

// Relights `file` with the wrong `flags`: exit 2, the check's figures, `hint`, no output.
void requireRejected(const fs::path& file, const std::string& flags, const std::string& what,
                     const std::string& hint) {
    const Foreign& fo = foreign();
    const fs::path out = fo.dir / "wrong.exr";
    fs::remove(out);
    fs::remove(fo.dir / "wrong.png");
    const Run r = relight(file, "pillar", out, flags, fo.dir);
    INFO(file.string() << " " << flags << ": " << r.err);
    CHECK(r.status == 2);
    CHECK_THAT(r.err,
               StartsWith("sandref: error: " + file.string() + ": the geometry check fails: "));
    CHECK_THAT(r.err, Contains(what));
    CHECK_THAT(r.err, Contains("; hint: " + hint + " ("));
    CHECK_THAT(r.err, Contains("\ngeometry check FAILED: coverage "));
    CHECK(r.out.empty());
    CHECK_FALSE(fs::exists(out));
    CHECK_FALSE(fs::exists(fo.dir / "wrong.png"));
}

} // namespace

TEST_CASE("relight conventions: every depth convention relights within the replay rule",
          "[cli][relight][conventions]") {
    const Foreign& fo = foreign();
    const double n = fo.n, f = fo.f;
    const auto d01 = [&](double Z) { return static_cast<float>(f * (Z - n) / (Z * (f - n))); };
    const auto rev = [&](double Z) { return static_cast<float>(n * (f - Z) / (Z * (f - n))); };
    const auto revInf = [&](double Z) { return static_cast<float>(n / Z); };
    const auto view = [&](double Z) { return static_cast<float>(Z); };
    const auto ndc = [&](double Z) {
        return static_cast<float>((f + n) / (f - n) - 2.0 * f * n / ((f - n) * Z));
    };
    const fs::path p01 = withDepth("window01.exr", d01, 1.0f);
    const fs::path pRev = withDepth("reversed.exr", rev, 0.0f);
    const fs::path pInf = withDepth("reversed-infinite.exr", revInf, 0.0f);
    const fs::path pView = withDepth("view.exr", view, 0.0f);
    const fs::path pNdc = withDepth("ndc.exr", ndc, 1.0f);
    requireRelit(p01, "--depth window01", "reconstructed (--depth window01)");
    requireRelit(pRev, "--depth reversed", "reconstructed (--depth reversed)");
    requireRelit(pInf, "--depth reversed-infinite", "reconstructed (--depth reversed-infinite)");
    requireRelit(pView, "--depth view --map windowDepth=windowDepth",
                 "reconstructed (--depth view)");
    requireRelit(pNdc, "--depth ndc", "reconstructed (--depth ndc)");
    // sandref's own view depth Z, read by --depth view without a map.
    requireRelit(fo.render, "--depth view --position reconstruct", "reconstructed (--depth view)");

    SECTION("each wrong declaration fails the geometry check and names the right one") {
        requireRejected(pRev, "", "pixels lie off the scene's surface",
                        "the data fits --depth reversed");
        requireRejected(pInf, "--depth reversed", "pixels lie off the scene's surface",
                        "the data fits --depth reversed-infinite");
        requireRejected(pView, "", "pixels lie off the scene's surface",
                        "the data fits --depth view");
        requireRejected(pNdc, "--depth window", "pixels lie off the scene's surface",
                        "the data fits --depth ndc");
        requireRejected(fo.render, "--depth reversed --position reconstruct",
                        "pixels lie off the scene's surface", "the data fits --depth window");
    }
}

TEST_CASE("relight conventions: normal encodings, rows and engine names",
          "[cli][relight][conventions]") {
    const Foreign& fo = foreign();
    const fs::path unorm = fo.dir / "unorm.exr";
    writeEdited(fo.image, unorm, [](const std::string& c, std::vector<float>& v) {
        if (c.starts_with("Nshade.")) {
            for (float& x : v) {
                x = x * 0.5f + 0.5f;
            }
        }
        return c;
    });
    const fs::path oct = withOctahedral("octahedral.exr", false, false);
    const fs::path octU = withOctahedral("octahedral-unorm.exr", true, false);
    const fs::path octZ = withOctahedral("octahedral-z.exr", false, true);
    const fs::path gl = fo.dir / "bottom-up.exr";
    writeEdited(fo.image, gl, keep, false, /*flipRows=*/true);
    // Engine names: every channel renamed, and no P.* (the depth gives the position).
    const fs::path engine = fo.dir / "engine.exr";
    const std::vector<std::pair<std::string, std::string>> names{
        {"Nshade.X", "gbuf1.R"},  {"Nshade.Y", "gbuf1.G"},   {"Nshade.Z", "gbuf1.B"},
        {"albedo.R", "gbuf0.R"},  {"albedo.G", "gbuf0.G"},   {"albedo.B", "gbuf0.B"},
        {"sandMask", "gbuf0.A"},  {"roughness", "gbuf2.R"},  {"sparkleValue", "gbuf2.B"},
        {"windowDepth", "depth"}, {"materialId", "material"}};
    std::string map;
    writeEdited(fo.image, engine, [&](const std::string& c, std::vector<float>&) {
        if (c.starts_with("P.")) {
            return std::string();
        }
        for (const auto& [ours, theirs] : names) {
            if (c == ours) {
                return theirs;
            }
        }
        return c;
    });
    for (const auto& [ours, theirs] : names) {
        map += (map.empty() ? "" : ",") + ours + "=" + theirs;
    }

    requireRelit(unorm, "--normal-encoding unorm", "stored");
    requireRelit(oct, "--normal-encoding octahedral", "stored");
    requireRelit(octU, "--normal-encoding octahedral-unorm", "stored");
    requireRelit(gl, "--flip-y", "stored");
    requireRelit(engine, "--map " + map, "reconstructed");

    SECTION("each wrong declaration fails the geometry check and names the right one") {
        requireRejected(unorm, "", "decoded normals are not unit length",
                        "the normals fit --normal-encoding unorm");
        requireRejected(fo.render, "--normal-encoding unorm", "decoded normals are not unit length",
                        "the normals fit --normal-encoding signed");
        requireRejected(octZ, "", "decoded normals are not unit length",
                        "the normals fit --normal-encoding octahedral");
        requireRejected(oct, "--normal-encoding octahedral-unorm",
                        "degrees away from the scene's surface",
                        "the normals fit --normal-encoding octahedral");
        requireRejected(fo.render, "--normal-encoding octahedral",
                        "the file's octahedral normals hold a unit vector in Nshade.X, .Y and .Z "
                        "on 7422 of 7422 pixels",
                        "the normals fit --normal-encoding signed");
        requireRejected(gl, "", "the coverage matches the picture upside down better",
                        "the data fits --flip-y");
        requireRejected(fo.render, "--flip-y",
                        "the coverage matches the picture upside down better",
                        "the data fits without --flip-y");
    }
    SECTION("octahedral normals declared signed: Nshade.Z is missing, with the hint") {
        const Run r = relight(oct, "pillar", fo.dir / "wrong.exr", "", fo.dir);
        CHECK(r.status == 2);
        CHECK_THAT(r.err, StartsWith("sandref: error: " + oct.string() +
                                     ": no channel 'Nshade.Z': the shading normal (two channels "
                                     "only: octahedral? --normal-encoding octahedral or "
                                     "octahedral-unorm)\n"));
        CHECK_FALSE(fs::exists(fo.dir / "wrong.exr"));
    }
}

TEST_CASE("relight conventions: names are checked against the schema",
          "[cli][relight][conventions]") {
    const Foreign& fo = foreign();
    const std::string all = "P.X, P.Y, P.Z, windowDepth, Z, Nshade.X, Nshade.Y, Nshade.Z, "
                            "albedo.R, albedo.G, albedo.B, sandMask, roughness, sparkleValue, "
                            "materialId, A";
    for (const char* key : {"albedo.r", "Roughnes"}) {
        INFO(key);
        const Run r = relight(fo.render, "pillar", fo.dir / "wrong.exr",
                              std::string("--map ") + key + "=x", fo.dir);
        CHECK(r.status == 2);
        CHECK(r.err == "sandref: error: --map " + std::string(key) + "=x: '" + key +
                           "' is not a channel of the G-buffer schema; the channels are " + all +
                           " (docs/relight.md)\n");
        CHECK_FALSE(fs::exists(fo.dir / "wrong.exr"));
    }
    // docs/relight.md holds the schema table relight prints with a missing-channel error.
    {
        const Run r =
            relight(fo.render, "pillar", fo.dir / "wrong.exr", "--map Nshade.X=nx", fo.dir);
        CHECK(r.status == 2);
        const std::string head = "--map OURS=THEIRS reads OURS from the file's THEIRS):\n";
        const std::size_t at = r.err.find(head);
        REQUIRE(at != std::string::npos);
        const std::string table = r.err.substr(at + head.size());
        CHECK(lines(table) == 11u); // the header and one line per row
        CHECK_THAT(slurp(kSource + "/docs/relight.md"),
                   Contains("<!-- schema:begin -->\n```\n" + table + "```\n<!-- schema:end -->"));
    }
    // A file-side name the file lacks is named, even for a channel this scene does not need.
    const Run m =
        relight(fo.render, "pillar", fo.dir / "wrong.exr", "--map sandMask=gbuf0.A", fo.dir);
    CHECK(m.status == 2);
    CHECK_THAT(m.err, StartsWith("sandref: error: " + fo.render.string() +
                                 ": no channel 'gbuf0.A' (read for sandMask through --map): "
                                 "named by --map\n"));
    // Unknown convention names list the valid ones.
    const Run d = relight(fo.render, "pillar", fo.dir / "wrong.exr", "--depth linear", fo.dir);
    CHECK(d.status == 2);
    CHECK_THAT(d.err, Contains("window,window01,reversed,reversed-infinite,view,ndc"));
    const Run e =
        relight(fo.render, "pillar", fo.dir / "wrong.exr", "--normal-encoding spherical", fo.dir);
    CHECK(e.status == 2);
    CHECK_THAT(e.err, Contains("signed,unorm,octahedral,octahedral-unorm"));
    CHECK_FALSE(fs::exists(fo.dir / "wrong.exr"));
}

TEST_CASE("relight conventions: a sun-only scene fails a wrong depth convention too; coverage "
          "from a reversed depth",
          "[cli][relight][conventions]") {
    // dunes has one material and one sun, whose shading does not read P: the replay of a wrong
    // depth would pass, the geometry check does not. Without materialId the coverage is where
    // the reversed depth is not 0. (The reversed path is also the most precise: 1.4e-7 of Z
    // against the raster, the window path's 2e-5.)
    const fs::path d = tempDir("relight-conventions-sun");
    const fs::path gb = renderSmall("dunes", d);
    const Image img = readImage(gb.string());
    const Scene scene = loadScene(scenePath("dunes"));
    const double n = scene.camera.near, f = scene.camera.far;
    writeEdited(img, d / "reversed.exr", [&](const std::string& c, std::vector<float>& v) {
        if (c.starts_with("P.") || c == "materialId" || c == "sandMask") {
            return std::string(); // (a mask would contradict the wrong coverage first)
        }
        if (c == "windowDepth") {
            for (float& x : v) {
                const double Z = viewDepthOfWindow(x, n, f);
                x = x < 1.0f ? static_cast<float>(n * (f - Z) / (Z * (f - n))) : 0.0f;
            }
        }
        return c;
    });
    const Run ok = relight(d / "reversed.exr", "dunes", d / "ok.exr", "--depth reversed", d);
    INFO(ok.err);
    REQUIRE(ok.status == 0);
    const Image relit = readImage((d / "ok.exr").string());
    const compare::Agreement a = compare::measureAgreement(img, relit, compare::layerRules(img));
    CHECK(a.coverageDiffers == 0);
    for (const compare::LayerAgreement& l : a.layers) {
        INFO(l.name);
        CHECK(l.outliers == 0u);
    }
    const Run bad = relight(d / "reversed.exr", "dunes", d / "bad.exr", "", d);
    CHECK(bad.status == 2);
    CHECK_THAT(bad.err,
               Contains("the geometry check fails: the coverage differs from the scene's"));
    CHECK_THAT(bad.err, Contains("; hint: the data fits --depth reversed ("));
    CHECK_FALSE(fs::exists(d / "bad.exr"));
    fs::remove_all(d);
}

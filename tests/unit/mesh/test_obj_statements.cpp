// OBJ statements sandref does not read: skipped and counted, never refused, and never handed
// to tinyobjloader; malformed statements that sandref does read stay errors with their line.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "sandref/core/error.h"
#include "sandref/mesh/geometry.h"
#include "sandref/mesh/mesh.h"
#include "support/errors.h"

using namespace sandref;
using sandref::test::errorOf;

namespace {

const std::string kTriangle = "v 0 0 0\nv 1 0 0\nv 0 0 -1\nf 1 2 3\n";

std::vector<std::string> statementNames(const Mesh& m) {
    std::vector<std::string> names;
    for (const SkippedStatement& s : m.skipped) {
        names.push_back(s.statement + " " + std::to_string(s.count) + " @" +
                        std::to_string(s.firstLine));
    }
    return names;
}

} // namespace

TEST_CASE("parseObj: statements sandref does not read are counted per statement", "[mesh][obj]") {
    // tinyobjloader's skin-weight.obj (line 13: vw), the free-form and display statements of
    // the OBJ format, a tag, and any other word.
    const std::string text = kTriangle + "vw 0 0 0.25 1 0.75\nvw 1 -1 0.5\ncstype bspline\n" +
                             "deg 3 3\nmg 1 0.5\nbevel on\nlod 5\nusemap m\nmaplib a.map\n" +
                             "trace_obj t.obj\nshadow_obj s.obj\nt crease 8192/8192/8192 1\n" +
                             "curv 0 1 1 2\nparm u 0 1\nend\nvw 2 0 1\n";
    const Mesh m = parseObj(text, "m.obj", Transform{}, 0);
    CHECK(m.triangleCount() == 1u);
    CHECK(m.positions.size() == 3u);
    // A `vw` with a negative joint makes tinyobjloader refuse the file, and a `t` line makes it
    // allocate 24 576 values: neither reaches it.
    CHECK(statementNames(m) ==
          std::vector<std::string>{"vw 3 @5", "cstype 1 @7", "deg 1 @8", "mg 1 @9", "bevel 1 @10",
                                   "lod 1 @11", "usemap 1 @12", "maplib 1 @13", "trace_obj 1 @14",
                                   "shadow_obj 1 @15", "t 1 @16", "curv 1 @17", "parm 1 @18",
                                   "end 1 @19"});
    // Statements sandref knows and does not need are not counted.
    CHECK(parseObj(kTriangle + "g a\no b\ns 1\nusemtl x\nmtllib y.mtl\nvp 0.5\n", "m.obj",
                   Transform{}, 0)
              .skipped.empty());
}

TEST_CASE("parseObj: skipped names are bounded and printable", "[mesh][obj]") {
    std::string text = kTriangle;
    for (int k = 0; k < 40; ++k) {
        text += "word" + std::to_string(k) + "\n";
    }
    text += std::string(40, 'x') + "\n\x01\x7F z\n";
    const Mesh m = parseObj(text, "m.obj", Transform{}, 0);
    REQUIRE(m.skipped.size() == 33u); // 32 names, then "..."
    CHECK(m.skipped[31].statement == "word31");
    CHECK(m.skipped[32].statement == "...");
    CHECK(m.skipped[32].count == 8 + 2); // word32..word39, the long word, the control bytes
    CHECK(m.skipped[32].firstLine == 4 + 32 + 1);
}

TEST_CASE("parseObj: malformed statements that sandref reads stay errors", "[mesh][obj]") {
    const auto err = [](const std::string& text) {
        return errorOf([&] { (void)parseObj(text, "m.obj", Transform{}, 0); });
    };
    CHECK(err("vw 0 0 1\nv 0 0\n" + kTriangle) ==
          "m.obj:2: vertex: expected 3, 4, 6 or 7 numbers, got 2");
    CHECK(err("cstype bspline\n" + kTriangle + "f 1 2 9\n") ==
          "m.obj:6: face refers to vertex 9, but 3 vertices are defined before it");
    CHECK(err("lod 1\nvn 0 1\n" + kTriangle) == "m.obj:2: normal: expected 3 numbers, got 2");
    CHECK(err("deg 3\nvt x 0\n" + kTriangle) == "m.obj:2: texture coordinate: 'x' is not a number");
}

TEST_CASE("describeSkipped: one line for every file", "[mesh][obj]") {
    Geometry::SkippedInFile a{"a.obj", {{"vw", 2, 13}, {"cstype", 1, 20}}};
    Geometry::SkippedInFile b{"b.obj", {{"lod", 4, 1}}};
    CHECK(describeSkipped({}).empty());
    CHECK(describeSkipped({a, b}) ==
          "a.obj: vw 2 (first at line 13), cstype 1 (line 20); b.obj: lod 4 (first at line 1)");
}

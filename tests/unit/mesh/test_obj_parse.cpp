// parseObj and loadObj on hostile text (mesh/mesh.h): line ends, indices, faces, numbers, limits
// and a deterministic mutation test.
#include <catch2/catch.hpp>

#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "sandref/core/error.h"
#include "sandref/mesh/mesh.h"
#include "support/errors.h"

using namespace sandref;
using sandref::test::errorOf;

namespace {

const std::string kObjDir = std::string(SANDREF_SOURCE_DIR) + "/tests/data/scene/obj/";
const std::string kPillar = std::string(SANDREF_SOURCE_DIR) + "/scenes/meshes/pillar.obj";

// parseObj's message for `text` (named "m.obj"), or "" when it loads.
std::string objError(const std::string& text) {
    return errorOf([&] { (void)parseObj(text, "m.obj", Transform{}, 0); });
}

// The same text with every "\n" replaced by `eol` (or by a mix of LF, CRLF and CR).
std::string withEol(const std::string& text, const std::string& eol) {
    std::string out;
    int k = 0;
    for (const char c : text) {
        if (c != '\n') {
            out += c;
            continue;
        }
        if (eol == "mixed") {
            static const char* const kCycle[] = {"\r", "\r\n", "\n"};
            out += kCycle[k++ % 3];
        } else {
            out += eol;
        }
    }
    return out;
}

// A unit quad (two triangles sharing two corners) and one more triangle: 7 corners
// de-duplicated to 6 vertices, 3 triangles; comments and a blank line in between.
const std::string kQuadAndTriangle = "# quad and triangle\n"
                                     "v 0 0 0\n"
                                     "v 1 0 0   # trailing comment\n"
                                     "v 1 0 -1\n"
                                     "v 0 0 -1\n"
                                     "\n"
                                     "v 5 0 0\n"
                                     "v 6 0 0\n"
                                     "v 5 1 0\n"
                                     "f 1 2 3 4 # a comment after a face\n"
                                     "f 5 6 7\n";

} // namespace

TEST_CASE("parseObj: LF, CRLF, lone CR and mixed line ends are one rule", "[mesh][obj]") {
    const Mesh ref = parseObj(kQuadAndTriangle, "m.obj", Transform{}, 4);
    CHECK(ref.positions.size() == 7u);
    CHECK(ref.triangleCount() == 3u);
    CHECK(ref.material == 4);
    for (const std::string eol : {"\n", "\r\n", "\r", "mixed"}) {
        INFO("line end " << (eol == "\n"     ? "LF"
                             : eol == "\r"   ? "CR"
                             : eol == "\r\n" ? "CRLF"
                                             : eol));
        const std::string text = withEol(kQuadAndTriangle, eol);
        const Mesh m = parseObj(text, "m.obj", Transform{}, 4);
        CHECK(m.positions.size() == 7u);
        CHECK(m.triangleCount() == 3u);
        CHECK(m.positions == ref.positions);
        CHECK(m.indices == ref.indices);
        CHECK(m.normals == ref.normals);
        // A face index out of range is reported on its own line (13), whatever ends the lines.
        CHECK(objError(text + withEol("f 1 2 3\nf 5 6 8\n", eol)) ==
              "m.obj:13: face refers to vertex 8, but 7 vertices are defined before it");
        // A comment hides the rest of its line only: after a lone CR (or any line end) comes
        // a new line that is checked (this face once reached the copy loop unchecked).
        CHECK(objError(text + withEol("f 1 2 3 # comment\nf 1 2 99\n", eol)) ==
              "m.obj:13: face refers to vertex 99, but 7 vertices are defined before it");
        CHECK(objError(text + withEol("v 9 9 9 # comment\nf 1 2 99\n", eol)) ==
              "m.obj:13: face refers to vertex 99, but 8 vertices are defined before it");
        CHECK(objError(text + withEol("vt 0 0\nf 1/1 2/2 3/1\n", eol)) ==
              "m.obj:13: face refers to texture coordinate 2, but 1 texture coordinate is "
              "defined before it");
        CHECK(objError(text + withEol("f 1//1 2//1 3//1\n", eol)) ==
              "m.obj:12: face refers to normal 1, but 0 normals are defined before it");
    }
    // The line rule in detail: "\r\n" is one line end, "\n\r" two, "\r\r" two.
    const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 0 -1\n";
    CHECK(objError(tri + "\r\nf 1 2 4") ==
          "m.obj:5: face refers to vertex 4, but 3 vertices are defined before it");
    CHECK(objError(tri + "\n\rf 1 2 4") ==
          "m.obj:6: face refers to vertex 4, but 3 vertices are defined before it");
    CHECK(objError(tri + "\r\rf 1 2 4\r") ==
          "m.obj:6: face refers to vertex 4, but 3 vertices are defined before it");
    CHECK(objError("\xEF\xBB\xBF" + tri + "f 1 2 3").empty()); // a UTF-8 BOM is skipped
    CHECK(objError(tri + "f 1 2 3\n" + std::string("v 1 2 3\0\n", 9)) ==
          "m.obj:5: NUL byte (not an OBJ text file)");
}

TEST_CASE("loadObj: files with CRLF and lone CR line ends", "[mesh][obj]") {
    // The same mesh as quad_no_normals.obj, stored with other line ends (tests/data/scene/obj/
    // .gitattributes keeps the bytes as they are).
    const Mesh lf = loadObj(kObjDir + "quad_no_normals.obj", Transform{}, 0);
    for (const char* name : {"quad_crlf.obj", "quad_cr.obj"}) {
        INFO(name);
        const Mesh m = loadObj(kObjDir + name, Transform{}, 0);
        CHECK(m.positions.size() == 4u);
        CHECK(m.triangleCount() == 2u);
        CHECK(m.positions == lf.positions);
        CHECK(m.uvs == lf.uvs);
        CHECK(m.indices == lf.indices);
    }
    const std::string msg = errorOf([&] { (void)loadObj(kObjDir + "cr_bad_face.obj", {}, 0); });
    CHECK(msg.substr(msg.find("cr_bad_face.obj")) ==
          "cr_bad_face.obj:6: face refers to vertex 9, but 3 vertices are defined before it");
}

TEST_CASE("parseObj: negative, zero and huge indices", "[mesh][obj]") {
    const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 0 -1\nvt 0 0\nvn 0 1 0\n";
    // Negative indices count back from the last element defined so far.
    const Mesh rel = parseObj(tri + "f -3/-1/-1 -2/-1/-1 -1/-1/-1\n", "m.obj", Transform{}, 0);
    CHECK(rel.triangleCount() == 1u);
    CHECK(rel.positions.size() == 3u);
    CHECK(objError(tri + "f -4 -2 -1") ==
          "m.obj:6: face refers to vertex -4, but 3 vertices are defined before it");
    CHECK(objError(tri + "f 1/-2 2/1 3/1") ==
          "m.obj:6: face refers to texture coordinate -2, but 1 texture coordinate is defined "
          "before it");
    CHECK(objError(tri + "f 1//-2 2//1 3//1") ==
          "m.obj:6: face refers to normal -2, but 1 normal is defined before it");
    const std::string zero = " index 0 is invalid (OBJ indices start at 1; negative ones count "
                             "back from the last)";
    CHECK(objError(tri + "f 0 1 2") == "m.obj:6: face: vertex" + zero);
    CHECK(objError(tri + "f 1 2 -0") == "m.obj:6: face: vertex" + zero);
    CHECK(objError(tri + "f 1/0 2/1 3/1") == "m.obj:6: face: texture coordinate" + zero);
    CHECK(objError(tri + "f 1//0 2//1 3//1") == "m.obj:6: face: normal" + zero);
    // Huge values: tinyobjloader reads indices with atoi, so 4294967295 would wrap to -1 (the
    // last vertex) and 2^63 or more is undefined; the scan reads them exactly.
    for (const std::string big : {"4294967295", "4294967297", "2147483648", "-2147483649",
                                  "9223372036854775807", "99999999999999999999999999"}) {
        INFO(big);
        CHECK(objError(tri + "f 1 2 " + big) ==
              "m.obj:6: face refers to vertex " + big + ", but 3 vertices are defined before it");
        CHECK(objError(tri + "f 1/" + big + " 2/1 3/1") ==
              "m.obj:6: face refers to texture coordinate " + big +
                  ", but 1 texture coordinate is defined before it");
        CHECK(objError(tri + "f 1//" + big + " 2//1 3//1") ==
              "m.obj:6: face refers to normal " + big + ", but 1 normal is defined before it");
    }
    // Forward references are refused like any index past the end.
    CHECK(objError("v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 0 -1\n") ==
          "m.obj:3: face refers to vertex 3, but 2 vertices are defined before it");
    // Not integers.
    CHECK(objError(tri + "f 1 2 3.0") == "m.obj:6: face: bad vertex index '3.0'");
    CHECK(objError(tri + "f 1 2 +3") == "m.obj:6: face: bad vertex index '+3'");
    CHECK(objError(tri + "f 1 2 3x") == "m.obj:6: face: bad vertex index '3x'");
    CHECK(objError(tri + "f 1 2 /1") == "m.obj:6: face: bad vertex index ''");
}

TEST_CASE("parseObj: faces need 3 to 255 well-formed corners", "[mesh][obj]") {
    const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 0 -1\nvt 0 0\nvn 0 1 0\n";
    CHECK(objError(tri + "f") == "m.obj:6: face: needs at least 3 vertices, got 0");
    CHECK(objError(tri + "f 1") == "m.obj:6: face: needs at least 3 vertices, got 1");
    CHECK(objError(tri + "f 1 2") == "m.obj:6: face: needs at least 3 vertices, got 2");
    CHECK(objError(tri + "f 1 2 3\nl 1") == "m.obj:7: line: needs at least 2 vertices, got 1");
    CHECK(objError(tri + "f 1 2 3\np") == "m.obj:7: point: needs at least 1 vertex, got 0");
    CHECK(objError(tri + "f 1 2 3\nl 1 4") ==
          "m.obj:7: line refers to vertex 4, but 3 vertices are defined before it");
    CHECK(objError(tri + "f 1 2 3\nl 1 2\np 3").empty()); // accepted, not rendered
    for (const std::string corner : {"1/", "1//", "1/1/", "1/1/1/1", "1/1/1/"}) {
        INFO(corner);
        CHECK(objError(tri + "f 2 3 " + corner) == "m.obj:6: face: malformed corner '" + corner +
                                                       "' (expected v, v/vt, v/vt/vn or v//vn)");
    }
    // "1/ 2 3": tinyobjloader would read " 2" as the texture coordinate of corner 1.
    CHECK(objError(tri + "f 1/ 2 3") ==
          "m.obj:6: face: malformed corner '1/' (expected v, v/vt, v/vt/vn or v//vn)");
    // A polygon with 255 corners is triangulated; 256 are refused.
    std::string ring;
    for (int k = 0; k < 256; ++k) {
        const double a = 2.0 * std::numbers::pi * k / 256.0;
        ring += "v " + std::to_string(std::cos(a)) + " 0 " + std::to_string(-std::sin(a)) + "\n";
    }
    std::string f255 = "f", f256 = "f";
    for (int k = 1; k <= 256; ++k) {
        (k <= 255 ? f255 : f256) += " " + std::to_string(k);
    }
    f256 = f255 + f256.substr(1);
    CHECK(parseObj(ring + f255, "m.obj", Transform{}, 0).triangleCount() == 253u);
    CHECK(objError(ring + f256) == "m.obj:257: face: 256 vertices, more than 255 in one statement");
    CHECK(objError("v 0 0 0\n") == "m.obj: no triangles");
    CHECK(objError("") == "m.obj: no triangles");
    CHECK(objError("\r\n\r\r\n") == "m.obj: no triangles");
}

TEST_CASE("parseObj: NaN, Inf and out-of-range numbers in v, vn and vt", "[mesh][obj]") {
    const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 0 -1\n";
    const std::string face = "f 1/1/1 2/1/1 3/1/1\n";
    const std::string vtvn = "vt 0 0\nvn 0 1 0\n";
    for (const std::string bad :
         {"nan", "-nan", "NaN", "inf", "-inf", "infinity", "1e999", "-1e400"}) {
        INFO(bad);
        CHECK(objError("v 0 0 0\nv 1 " + bad + " 0\nv 0 0 -1\n" + vtvn + face) ==
              "m.obj:2: vertex: non-finite value '" + bad + "'");
        CHECK(objError(tri + "vt 0 0\nvn 0 " + bad + " 0\n" + face) ==
              "m.obj:5: normal: non-finite value '" + bad + "'");
        CHECK(objError(tri + "vt " + bad + " 0\nvn 0 1 0\n" + face) ==
              "m.obj:4: texture coordinate: non-finite value '" + bad + "'");
    }
    // Finite as a double, infinite as tinyobjloader's float.
    CHECK(objError("v 0 0 0\nv 1e39 0 0\nv 0 0 -1\n" + vtvn + face) ==
          "m.obj:2: vertex: value '1e39' is beyond the float range (about 3.4e38)");
    CHECK(objError(tri + "vt 0 -3.5e38\nvn 0 1 0\n" + face) ==
          "m.obj:4: texture coordinate: value '-3.5e38' is beyond the float range (about "
          "3.4e38)");
    // Finite as a float by correct rounding, infinite by tinyobjloader's own arithmetic: the
    // check of what tinyobjloader returned finds it (on the line of that statement).
    const std::string edge = "3.402823567797336e38";
    CHECK(objError("v 0 0 0\nv 1 0 " + edge + "\nv 0 0 -1\n" + vtvn + face) ==
          "m.obj:2: vertex: value 3 reads as a non-finite float");
    CHECK(objError(tri + "vt 0 0\nvn 0 -" + edge + " 0\n" + face) ==
          "m.obj:5: normal: value 2 reads as a non-finite float");
    CHECK(objError(tri + "vt " + edge + " 0\nvn 0 1 0\n" + face) ==
          "m.obj:4: texture coordinate: value 1 reads as a non-finite float");
    // The largest floats and underflows to zero are fine.
    CHECK(objError("v 0 0 0\nv 3.4e38 0 0\nv 0 1e-400 -1\n" + vtvn + face).empty());
    CHECK(objError(tri + "vt 0 0\nvn 0 1 0 0\n" + face) ==
          "m.obj:5: normal: expected 3 numbers, got 4");
    CHECK(objError(tri + "vt 0 0x1p3\nvn 0 1 0\n" + face) ==
          "m.obj:4: texture coordinate: '0x1p3' is not a number");
}

TEST_CASE("parseObj: size and count limits are stated errors", "[mesh][obj]") {
    const std::string big((std::size_t{256} << 20) + 1, ' ');
    CHECK(objError(big) == "m.obj: file too large (268435457 bytes > 268435456)");
    // 16 million triangles at most: one more is refused at its line, before tinyobjloader
    // allocates anything.
    std::string many = "v 0 0 0\nv 1 0 0\nv 0 0 -1\nv 1 0 -1\n";
    std::string f = "f";
    for (int k = 0; k < 102; ++k) { // 102 corners: 100 triangles
        f += " " + std::to_string(k % 4 + 1);
    }
    f += "\n";
    many.reserve(many.size() + f.size() * 160'001);
    for (int k = 0; k < 160'001; ++k) { // 160001 * 100 triangles
        many += f;
    }
    CHECK(objError(many) ==
          "m.obj:160005: more than 16000000 triangles (the limit of an OBJ file)");
}

TEST_CASE("parseObj: mutated files load or raise InputError, never anything else", "[mesh][obj]") {
    // A deterministic mini-fuzzer: byte edits biased towards what the OBJ syntax is made of
    // (line ends, comments, slashes, signs, digits). Every result is an InputError or a mesh
    // whose indices are in range (the ASan build checks that nothing is read out of bounds).
    std::ostringstream pillarBytes;
    pillarBytes << std::ifstream(kPillar, std::ios::binary).rdbuf();
    const std::string pillar = pillarBytes.str();
    const std::vector<std::string> seeds = {
        kQuadAndTriangle, withEol(kQuadAndTriangle, "mixed"), pillar.substr(0, 4000),
        "v 0 0 0\nv 1 0 0\nv 0 0 -1\nvt 0 0\nvt 1 0\nvn 0 1 0\nf 1/1/1 2/2/1 3/1/1\n"
        "f -3//-1 -2//-1 -1//-1\nl 1 2\np 3\ng a b\no x\ns off\nusemtl m\nf 1/2 2/1 3/2 1/1 2/2\n"};
    static const char kAlphabet[] = "\r\n#/-+0123456789 \tfv.enai\0"; // NUL included
    const std::string alphabet(kAlphabet, sizeof kAlphabet - 1);
    std::mt19937 rng(0x5A17u);
    int loaded = 0, refused = 0;
    for (int iter = 0; iter < 3000; ++iter) {
        std::string t = seeds[static_cast<std::size_t>(iter) % seeds.size()];
        const int edits = 1 + static_cast<int>(rng() % 4);
        for (int e = 0; e < edits && !t.empty(); ++e) {
            const std::size_t at = rng() % t.size();
            const char c = alphabet[rng() % alphabet.size()];
            switch (rng() % 4) {
            case 0: t[at] = c; break;
            case 1: t.insert(t.begin() + static_cast<std::ptrdiff_t>(at), c); break;
            case 2: t.erase(at, 1 + rng() % 8); break;
            default: { // repeat a stretch (a line, often) somewhere else
                const std::string part = t.substr(at, 1 + rng() % 40);
                t.insert(rng() % t.size(), part);
            }
            }
        }
        try {
            const Mesh m = parseObj(t, "fuzz.obj", Transform{}, 0);
            for (const std::uint32_t i : m.indices) {
                REQUIRE(i < m.positions.size());
            }
            REQUIRE(m.normals.size() == m.positions.size());
            ++loaded;
        } catch (const InputError& e) {
            const std::string msg = e.what();
            REQUIRE(msg.rfind("fuzz.obj", 0) == 0);
            REQUIRE(msg.find('\n') == std::string::npos);
            ++refused;
        }
    }
    CHECK(loaded > 100);
    CHECK(refused > 100);
}

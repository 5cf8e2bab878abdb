// Wavefront OBJ loading through tinyobjloader (Debian's shared library).
//
// One buffer, one line rule: the file's bytes are normalised once (LF, CRLF and a lone CR all
// end a line; '#' comments are cut; NUL bytes are refused), and that same buffer is both scanned
// here and handed to tinyobjloader through an istream, so both see the same lines and every
// line number reported is the one tinyobjloader counted. The scan is strict: it reports bad
// numbers, unknown statements, malformed or out-of-range indices and absurd counts with their
// line, before tinyobjloader runs (tinyobjloader reads "nan" silently as 0, "99999999999" through
// atoi, and only warns about bad indices). Then everything tinyobjloader returned is validated
// again on its own terms (array sizes, every index of every face, num_face_vertices, NaN/Inf in
// every array) before a single element is read, so no disagreement between the two can reach
// the copy loop.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <istream>
#include <limits>
#include <streambuf>
#include <string_view>
#include <system_error>
#include <unordered_map>

#include <tiny_obj_loader.h>

#include "mesh_internal.h"
#include "sandref/core/error.h"
#include "sandref/core/files.h"
#include "sandref/mesh/mesh.h"

namespace sandref {
namespace {

constexpr std::size_t kMaxObjBytes = std::size_t{256} << 20; // 256 MiB
constexpr long long kMaxTriangles = 16'000'000;              // 32-bit indices with ample margin
constexpr long long kMaxElements = 16'000'000;               // each of v, vt and vn statements
constexpr long long kMaxReferences = 48'000'000; // index references in all f, l and p statements
constexpr std::size_t kMaxCorners = 255;         // vertices in one f, l or p statement

[[noreturn]] void fail(const std::string& file, int line, const std::string& what) {
    throw InputError(formatInputError(file, line, "", what));
}

// The single line rule: LF, CRLF and a lone CR each end one line and become '\n'; everything
// from '#' to the end of its line is removed (tinyobjloader only knows whole-line comments);
// a leading UTF-8 byte order mark is dropped. NUL bytes (binary data) are refused.
std::string normalise(std::string_view bytes, const std::string& name) {
    if (bytes.size() >= 3 && bytes.substr(0, 3) == "\xEF\xBB\xBF") {
        bytes.remove_prefix(3);
    }
    std::string out;
    out.reserve(bytes.size());
    int line = 1;
    bool comment = false;
    for (std::size_t i = 0; i < bytes.size(); ++i) {
        const char c = bytes[i];
        if (c == '\n' || c == '\r') {
            if (c == '\r' && i + 1 < bytes.size() && bytes[i + 1] == '\n') {
                ++i;
            }
            out += '\n';
            ++line;
            comment = false;
        } else if (c == '\0') {
            fail(name, line, "NUL byte (not an OBJ text file)");
        } else if (c == '#') {
            comment = true;
        } else if (!comment) {
            out += c;
        }
    }
    return out;
}

// A stream buffer reading a string in place (no copy of a file that may be 256 MiB).
class ViewBuf : public std::streambuf {
public:
    explicit ViewBuf(std::string& s) { setg(s.data(), s.data(), s.data() + s.size()); }
};

// The words of one line (separated by spaces and tabs, as tinyobjloader separates them),
// one at a time: no allocation, however long the line.
class Words {
public:
    explicit Words(std::string_view s) : s_(s) {}
    bool next(std::string_view& w) {
        while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\t')) {
            ++pos_;
        }
        const std::size_t start = pos_;
        while (pos_ < s_.size() && s_[pos_] != ' ' && s_[pos_] != '\t') {
            ++pos_;
        }
        w = s_.substr(start, pos_ - start);
        return !w.empty();
    }
    // The number of words left after the current position.
    [[nodiscard]] std::size_t remaining() const {
        Words copy = *this;
        std::size_t n = 0;
        std::string_view w;
        while (copy.next(w)) {
            ++n;
        }
        return n;
    }

private:
    std::string_view s_;
    std::size_t pos_ = 0;
};

// Calls f(line number, first word, the rest) for every non-empty line of normalised text,
// until f returns false.
template <typename F>
void forEachStatement(const std::string& text, F&& f) {
    int line = 0;
    std::size_t pos = 0;
    while (pos < text.size()) {
        std::size_t end = text.find('\n', pos);
        if (end == std::string::npos) {
            end = text.size();
        }
        ++line;
        Words words(std::string_view(text.data() + pos, end - pos));
        pos = end + 1;
        std::string_view cmd;
        if (words.next(cmd) && !f(line, cmd, words)) {
            return;
        }
    }
}

// The line of the k-th (0-based) statement `cmd`, or 0 (for messages only).
int lineOfStatement(const std::string& text, std::string_view cmd, std::size_t k) {
    int found = 0;
    forEachStatement(text, [&](int line, std::string_view c, const Words&) {
        if (c == cmd && k-- == 0) {
            found = line;
            return false;
        }
        return true;
    });
    return found;
}

void checkNumbers(const std::string& file, int line, Words w,
                  std::initializer_list<std::size_t> allowed, const char* what) {
    const std::size_t n = w.remaining();
    if (std::find(allowed.begin(), allowed.end(), n) == allowed.end()) {
        std::string list;
        std::size_t k = 0;
        for (const std::size_t a : allowed) {
            if (k > 0) {
                list += k + 1 == allowed.size() ? " or " : ", ";
            }
            list += std::to_string(a);
            ++k;
        }
        fail(file, line,
             std::string(what) + ": expected " + list + " numbers, got " + std::to_string(n));
    }
    std::string_view s;
    while (w.next(s)) {
        double x = 0.0;
        const auto r = std::from_chars(s.data(), s.data() + s.size(), x);
        if (r.ptr != s.data() + s.size() ||
            (r.ec != std::errc() && r.ec != std::errc::result_out_of_range)) {
            fail(file, line, std::string(what) + ": '" + std::string(s) + "' is not a number");
        }
        if (r.ec == std::errc::result_out_of_range) {
            // Beyond double: an overflow unless the exponent is negative (an underflow, which
            // reads as 0 like any other tiny value).
            const std::size_t e = s.find_first_of("eE");
            const bool underflow =
                e != std::string_view::npos && e + 1 < s.size() && s[e + 1] == '-';
            if (!underflow) {
                fail(file, line, std::string(what) + ": non-finite value '" + std::string(s) + "'");
            }
            continue;
        }
        if (!std::isfinite(x)) {
            fail(file, line, std::string(what) + ": non-finite value '" + std::string(s) + "'");
        }
        if (!std::isfinite(static_cast<float>(x))) { // tinyobjloader stores floats
            fail(file, line,
                 std::string(what) + ": value '" + std::string(s) +
                     "' is beyond the float range (about 3.4e38)");
        }
    }
}

// One OBJ index (1-based, or negative = relative to the end) against `count` defined so far.
void checkIndex(const std::string& file, int line, const char* stmt, std::string_view text,
                long long count, const char* kind, const char* kinds) {
    long long i = 0;
    const auto r = std::from_chars(text.data(), text.data() + text.size(), i);
    const bool huge = r.ec == std::errc::result_out_of_range;
    if ((r.ec != std::errc() && !huge) || r.ptr != text.data() + text.size()) {
        fail(file, line,
             std::string(stmt) + ": bad " + kind + " index '" + std::string(text) + "'");
    }
    if (!huge && i == 0) {
        fail(file, line,
             std::string(stmt) + ": " + kind + " index 0 is invalid (OBJ indices " +
                 "start at 1; negative ones count back from the last)");
    }
    const long long resolved = huge ? 0 : (i > 0 ? i : count + i + 1);
    if (resolved < 1 || resolved > count) {
        fail(file, line,
             std::string(stmt) + " refers to " + kind + " " + std::string(text) + ", but " +
                 std::to_string(count) + " " + (count == 1 ? kind : kinds) +
                 (count == 1 ? " is" : " are") + " defined before it");
    }
}

// What the scan found: element counts, the triangles and index references to expect, and the
// statements it skipped.
struct ScanCounts {
    long long v = 0, vt = 0, vn = 0, triangles = 0, references = 0;
    std::vector<SkippedStatement> skipped; // in order of first appearance
};

// At most this many different skipped statement names are told apart; further ones are
// counted under "..." (a hostile file could otherwise hold millions of distinct words).
constexpr std::size_t kMaxSkippedNames = 32;
constexpr std::size_t kMaxStatementName = 32; // longer names are cut (messages only)

// Counts a statement sandref does not read under its name (printable ASCII, cut at 32
// characters) and blanks its line, so that tinyobjloader never parses it either: it would read
// a `t` tag line into up to 24 576 values and refuse a `vw` line it cannot read.
void skipStatement(std::vector<SkippedStatement>& skipped, int line, std::string_view cmd,
                   char* begin, char* end) {
    std::string name(cmd.substr(0, kMaxStatementName));
    for (char& c : name) {
        c = c > 0x20 && c < 0x7F ? c : '?';
    }
    auto it = std::find_if(skipped.begin(), skipped.end(),
                           [&](const SkippedStatement& k) { return k.statement == name; });
    if (it == skipped.end() && skipped.size() >= kMaxSkippedNames) {
        name = "...";
        it = std::find_if(skipped.begin(), skipped.end(),
                          [&](const SkippedStatement& k) { return k.statement == name; });
    }
    if (it == skipped.end()) {
        skipped.push_back({name, 0, line});
        it = skipped.end() - 1;
    }
    ++it->count;
    std::fill(begin, end, ' ');
}

// f / l / p corners: "v", "v/vt", "v/vt/vn" or "v//vn" (l and p: no normals needed, but
// tinyobjloader parses them the same way, so the same forms are accepted).
void checkCorners(const std::string& file, int line, const char* stmt, Words w,
                  const ScanCounts& n) {
    std::string_view ref;
    while (w.next(ref)) {
        const std::size_t s1 = ref.find('/');
        const std::size_t s2 = s1 == std::string_view::npos ? s1 : ref.find('/', s1 + 1);
        const bool malformed =
            (s1 != std::string_view::npos && s2 == std::string_view::npos &&
             s1 + 1 == ref.size()) ||
            (s2 != std::string_view::npos &&
             (s2 + 1 == ref.size() || ref.find('/', s2 + 1) != std::string_view::npos));
        if (malformed) { // "1/", "1/2/", "1//", "1/2/3/4"
            fail(file, line,
                 std::string(stmt) + ": malformed corner '" + std::string(ref) +
                     "' (expected v, v/vt, v/vt/vn or v//vn)");
        }
        checkIndex(file, line, stmt, ref.substr(0, s1), n.v, "vertex", "vertices");
        if (s1 == std::string_view::npos) {
            continue;
        }
        const std::string_view vt =
            ref.substr(s1 + 1, s2 == std::string_view::npos ? std::string_view::npos : s2 - s1 - 1);
        if (!vt.empty()) {
            checkIndex(file, line, stmt, vt, n.vt, "texture coordinate", "texture coordinates");
        }
        if (s2 != std::string_view::npos) {
            checkIndex(file, line, stmt, ref.substr(s2 + 1), n.vn, "normal", "normals");
        }
    }
}

// Checks every statement the renderer relies on, with the line of the first problem, and
// bounds the counts before tinyobjloader allocates anything. Every other statement (the OBJ
// format's curves and surfaces, display attributes, skin weights, tags, and any unknown word)
// is counted and blanked (skipStatement).
ScanCounts scan(const std::string& file, std::string& text) {
    ScanCounts n;
    const auto bound = [&](int line, long long count, long long limit, const char* what) {
        if (count > limit) {
            fail(file, line,
                 std::string("more than ") + std::to_string(limit) + " " + what +
                     " (the limit of an OBJ file)");
        }
    };
    forEachStatement(text, [&](int line, std::string_view cmd, const Words& w) {
        if (cmd == "v") {
            checkNumbers(file, line, w, {3, 4, 6, 7}, "vertex"); // x y z [w] or x y z r g b
            bound(line, ++n.v, kMaxElements, "vertices");
        } else if (cmd == "vt") {
            checkNumbers(file, line, w, {1, 2, 3}, "texture coordinate");
            bound(line, ++n.vt, kMaxElements, "texture coordinates");
        } else if (cmd == "vn") {
            checkNumbers(file, line, w, {3}, "normal");
            bound(line, ++n.vn, kMaxElements, "normals");
        } else if (cmd == "f" || cmd == "l" || cmd == "p") {
            const bool face = cmd == "f";
            const char* stmt = face ? "face" : cmd == "l" ? "line" : "point";
            const std::size_t minimum = face ? 3 : cmd == "l" ? 2 : 1;
            const std::size_t corners = w.remaining();
            if (corners < minimum) {
                fail(file, line,
                     std::string(stmt) + ": needs at least " + std::to_string(minimum) +
                         (minimum == 1 ? " vertex" : " vertices") + ", got " +
                         std::to_string(corners));
            }
            if (corners > kMaxCorners) { // tinyobjloader's ear clipping is quadratic or worse
                fail(file, line,
                     std::string(stmt) + ": " + std::to_string(corners) + " vertices, more than " +
                         std::to_string(kMaxCorners) + " in one statement");
            }
            n.references += static_cast<long long>(corners);
            bound(line, n.references, kMaxReferences, "vertex references in f, l and p");
            if (face) {
                n.triangles += static_cast<long long>(corners) - 2;
                bound(line, n.triangles, kMaxTriangles, "triangles");
            }
            checkCorners(file, line, stmt, w, n);
        } else if (cmd == "vp" || cmd == "g" || cmd == "o" || cmd == "s" || cmd == "usemtl" ||
                   cmd == "mtllib") {
            // accepted and not needed (materials come from the scene file)
        } else {
            // The statement's words lie in `text`; its line ends at the next '\n'.
            char* begin = text.data() + (cmd.data() - text.data());
            const std::size_t eol = text.find('\n', static_cast<std::size_t>(begin - text.data()));
            char* end = text.data() + (eol == std::string::npos ? text.size() : eol);
            skipStatement(n.skipped, line, cmd, begin, end);
        }
        return true;
    });
    return n;
}

// tinyobjloader's own error ("... line 12.)" or "line: 12"): its first line, and the digits
// after "line" as the line number.
[[noreturn]] void failFromLoader(const std::string& file, std::string msg) {
    int line = 0;
    const std::size_t at = msg.find("line");
    if (at != std::string::npos) {
        std::size_t p = msg.find_first_of("0123456789", at);
        while (p != std::string::npos && p < msg.size() && msg[p] >= '0' && msg[p] <= '9' &&
               line < 100'000'000) {
            line = line * 10 + (msg[p] - '0');
            ++p;
        }
    }
    msg = msg.substr(0, msg.find('\n'));
    fail(file, line, msg.empty() ? "cannot parse OBJ file" : "tinyobjloader: " + msg);
}

// Everything tinyobjloader returned, checked on its own terms before any element is read.
void validateLoaded(const std::string& file, const std::string& text, const ScanCounts& n,
                    const tinyobj::attrib_t& attrib, const std::vector<tinyobj::shape_t>& shapes) {
    if (attrib.vertices.size() % 3 != 0 || attrib.normals.size() % 3 != 0 ||
        attrib.texcoords.size() % 2 != 0 ||
        attrib.vertices.size() / 3 != static_cast<std::size_t>(n.v) ||
        attrib.normals.size() / 3 != static_cast<std::size_t>(n.vn) ||
        attrib.texcoords.size() / 2 != static_cast<std::size_t>(n.vt)) {
        fail(file, 0,
             "tinyobjloader read " + std::to_string(attrib.vertices.size()) + " vertex, " +
                 std::to_string(attrib.normals.size()) + " normal and " +
                 std::to_string(attrib.texcoords.size()) +
                 " texture coordinate values, but the file has " + std::to_string(n.v) + " v, " +
                 std::to_string(n.vn) + " vn and " + std::to_string(n.vt) + " vt statements");
    }
    const auto finite = [&](const std::vector<tinyobj::real_t>& a, std::size_t per, const char* cmd,
                            const char* what) {
        for (std::size_t k = 0; k < a.size(); ++k) {
            if (!std::isfinite(a[k])) {
                fail(file, lineOfStatement(text, cmd, k / per),
                     std::string(what) + ": value " + std::to_string(k % per + 1) +
                         " reads as a non-finite float");
            }
        }
    };
    finite(attrib.vertices, 3, "v", "vertex");
    finite(attrib.normals, 3, "vn", "normal");
    finite(attrib.texcoords, 2, "vt", "texture coordinate");
    finite(attrib.colors, 3, "v", "vertex colour");

    const auto nv = static_cast<long long>(attrib.vertices.size() / 3);
    const auto nvn = static_cast<long long>(attrib.normals.size() / 3);
    const auto nvt = static_cast<long long>(attrib.texcoords.size() / 2);
    long long triangles = 0;
    for (const tinyobj::shape_t& shape : shapes) {
        const std::vector<tinyobj::index_t>& idx = shape.mesh.indices;
        std::size_t corners = 0;
        for (const unsigned int fv : shape.mesh.num_face_vertices) {
            if (fv != 3) {
                fail(file, 0,
                     "tinyobjloader returned a face of " + std::to_string(fv) +
                         " vertices after triangulation");
            }
            corners += fv;
        }
        if (corners != idx.size()) {
            fail(file, 0,
                 "tinyobjloader returned " + std::to_string(idx.size()) + " face corners for " +
                     std::to_string(shape.mesh.num_face_vertices.size()) + " triangles");
        }
        triangles += static_cast<long long>(shape.mesh.num_face_vertices.size());
        for (std::size_t c = 0; c < idx.size(); ++c) {
            const auto check = [&](int i, long long count, bool optional, const char* kind,
                                   const char* kinds) {
                if ((optional && i == -1) || (i >= 0 && i < count)) {
                    return;
                }
                fail(file, 0,
                     "triangle " + std::to_string(c / 3 + 1) + " of shape '" + shape.name +
                         "' refers to " + kind + " " + std::to_string(i + 1) + ", but " +
                         std::to_string(count) + " " + kinds + " are defined");
            };
            check(idx[c].vertex_index, nv, false, "vertex", "vertices");
            check(idx[c].normal_index, nvn, true, "normal", "normals");
            check(idx[c].texcoord_index, nvt, true, "texture coordinate", "texture coordinates");
        }
    }
    if (triangles > kMaxTriangles) {
        fail(file, 0,
             "too many triangles (" + std::to_string(triangles) + " > " +
                 std::to_string(kMaxTriangles) + ")");
    }
}

// Unit length to float precision: |n.n - 1| <= 2^-22. A unit vector rounded to float has
// |n.n - 1| <= 2^-23 (each component moves by at most 2^-24 of itself), so every normal sandref
// computes and rounds passes, with a factor 2 to spare.
bool unitInFloat(const DVec3& n) {
    return std::abs(glm::dot(n, n) - 1.0) <= 0x1p-22;
}

// A normal as read: unit length in double, then float; +Y where it vanishes.
Vec3 normalised(const DVec3& n) {
    return Vec3(glm::dot(n, n) > 0.0 ? glm::normalize(n) : DVec3(0.0, 1.0, 0.0));
}

struct CornerKey {
    int v, vn, vt;
    bool operator==(const CornerKey&) const = default;
};
struct CornerHash {
    std::size_t operator()(const CornerKey& k) const noexcept {
        std::size_t h = static_cast<std::size_t>(static_cast<unsigned>(k.v));
        h = h * 1000003u ^ static_cast<std::size_t>(static_cast<unsigned>(k.vn));
        return h * 1000003u ^ static_cast<std::size_t>(static_cast<unsigned>(k.vt));
    }
};

} // namespace

Mesh parseObj(std::string_view bytes, const std::string& name, const Transform& xf, int material) {
    if (bytes.size() > kMaxObjBytes) {
        fail(name, 0,
             "file too large (" + std::to_string(bytes.size()) + " bytes > " +
                 std::to_string(kMaxObjBytes) + ")");
    }
    std::string text = normalise(bytes, name);
    const ScanCounts counts = scan(name, text);
    if (counts.triangles == 0) {
        fail(name, 0, "no triangles");
    }

    tinyobj::attrib_t attrib;
    std::vector<tinyobj::shape_t> shapes;
    std::vector<tinyobj::material_t> materials;
    std::string warn, err;
    {
        ViewBuf buf(text);
        std::istream in(&buf);
        // No material reader: mtllib is ignored (materials come from the scene file).
        if (!tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, &in, nullptr,
                              /*triangulate=*/true, /*default_vcols_fallback=*/false)) {
            failFromLoader(name, err);
        }
    }
    validateLoaded(name, text, counts, attrib, shapes);

    std::size_t triangles = 0;
    for (const tinyobj::shape_t& shape : shapes) {
        triangles += shape.mesh.num_face_vertices.size();
    }
    if (triangles == 0) {
        fail(name, 0, "no triangles");
    }

    const auto position = [&](int v) {
        const auto b = static_cast<std::size_t>(v) * 3;
        return DVec3(attrib.vertices[b], attrib.vertices[b + 1], attrib.vertices[b + 2]);
    };
    // Area-weighted face normals per position, for corners without a normal.
    std::vector<DVec3> faceNormalSum(attrib.vertices.size() / 3, DVec3(0.0));
    bool anyUv = false;
    for (const tinyobj::shape_t& shape : shapes) {
        const std::vector<tinyobj::index_t>& idx = shape.mesh.indices;
        for (std::size_t c = 0; c + 2 < idx.size(); c += 3) {
            const DVec3 p0 = position(idx[c].vertex_index);
            const DVec3 n = glm::cross(position(idx[c + 1].vertex_index) - p0,
                                       position(idx[c + 2].vertex_index) - p0); // |n| = 2 * area
            for (std::size_t k = 0; k < 3; ++k) {
                faceNormalSum[static_cast<std::size_t>(idx[c + k].vertex_index)] += n;
            }
        }
        for (const tinyobj::index_t& i : idx) {
            anyUv = anyUv || i.texcoord_index >= 0;
        }
    }

    Mesh mesh;
    mesh.material = material;
    const bool identity = modelMatrix(xf) == DMat4(1.0);
    std::vector<std::pair<std::size_t, Vec3>> stored; // normals kept as written (see below)
    std::unordered_map<CornerKey, std::uint32_t, CornerHash> corners;
    mesh.indices.reserve(triangles * 3);
    for (const tinyobj::shape_t& shape : shapes) {
        for (const tinyobj::index_t& i : shape.mesh.indices) {
            const CornerKey key{i.vertex_index, i.normal_index, i.texcoord_index};
            const auto [it, inserted] =
                corners.emplace(key, static_cast<std::uint32_t>(mesh.positions.size()));
            if (inserted) {
                mesh.positions.push_back(Vec3(position(i.vertex_index)));
                DVec3 n(0.0);
                if (i.normal_index >= 0) {
                    const auto b = static_cast<std::size_t>(i.normal_index) * 3;
                    n = DVec3(attrib.normals[b], attrib.normals[b + 1], attrib.normals[b + 2]);
                }
                if (!(glm::dot(n, n) > 0.0)) { // absent or zero: use the face normals
                    n = faceNormalSum[static_cast<std::size_t>(i.vertex_index)];
                } else if (identity && unitInFloat(n)) {
                    stored.emplace_back(mesh.normals.size(), Vec3(n));
                }
                mesh.normals.push_back(normalised(n));
                if (anyUv) {
                    Vec2 uv(0.0f);
                    if (i.texcoord_index >= 0) {
                        const auto b = static_cast<std::size_t>(i.texcoord_index) * 2;
                        uv = Vec2(attrib.texcoords[b], attrib.texcoords[b + 1]);
                    }
                    mesh.uvs.push_back(uv);
                }
            }
            mesh.indices.push_back(it->second);
        }
    }
    mesh.skipped = counts.skipped;
    detail::transformMesh(mesh, xf);
    // Under the identity, a normal that was unit to float precision is kept as written: the
    // renormalisations above can only move it by an ulp, and then an OBJ that holds exactly the
    // normals sandref rasterizes (sandref export-mesh) would not read back as them.
    for (const auto& [v, n] : stored) {
        mesh.normals[v] = n;
    }
    computeTangents(mesh); // in world space, from the transformed positions and normals
    return mesh;
}

Mesh loadObj(const std::string& path, const Transform& xf, int material) {
    const FileBytes f = readFileBounded(path, kMaxObjBytes, /*regularOnly=*/true);
    if (!f.problem.empty()) {
        fail(path, 0, "cannot read OBJ file: " + f.problem);
    }
    if (f.tooLarge) {
        fail(path, 0,
             "file too large (" + std::to_string(f.size) + " bytes > " +
                 std::to_string(kMaxObjBytes) + ")");
    }
    return parseObj(f.bytes, path, xf, material);
}

} // namespace sandref

// Wavefront OBJ loading through tinyobjloader. A strict line scanner runs first so that bad
// numbers, unknown statements and out-of-range face indices are reported with their line
// (tinyobjloader reads "nan" silently as 0 and only warns about bad indices).
#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string_view>
#include <unordered_map>

#include <tiny_obj_loader.h>

#include "mesh_internal.h"
#include "sandref/core/error.h"
#include "sandref/mesh/mesh.h"

namespace sandref {
namespace {

constexpr std::size_t kMaxTriangles = 16'000'000; // 32-bit indices with ample margin

[[noreturn]] void fail(const std::string& file, int line, const std::string& what) {
    throw InputError(formatInputError(file, line, "", what));
}

std::vector<std::string_view> splitWords(std::string_view s) {
    std::vector<std::string_view> words;
    std::size_t i = 0;
    while (i < s.size()) {
        while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) {
            ++i;
        }
        const std::size_t start = i;
        while (i < s.size() && s[i] != ' ' && s[i] != '\t') {
            ++i;
        }
        if (i > start) {
            words.push_back(s.substr(start, i - start));
        }
    }
    return words;
}

void checkNumbers(const std::string& file, int line, const std::vector<std::string_view>& w,
                  std::initializer_list<std::size_t> allowed, const char* what) {
    const std::size_t n = w.size() - 1;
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
    for (std::size_t k = 1; k < w.size(); ++k) {
        double x = 0.0;
        const auto r = std::from_chars(w[k].data(), w[k].data() + w[k].size(), x);
        if (r.ptr != w[k].data() + w[k].size() ||
            (r.ec != std::errc() && r.ec != std::errc::result_out_of_range)) {
            fail(file, line, std::string(what) + ": '" + std::string(w[k]) + "' is not a number");
        }
        if (r.ec == std::errc::result_out_of_range || !std::isfinite(x)) {
            fail(file, line, std::string(what) + ": non-finite value '" + std::string(w[k]) + "'");
        }
    }
}

// Resolves one OBJ index (1-based, or negative = relative to the end) against `count`.
void checkIndex(const std::string& file, int line, std::string_view text, long long count,
                const char* kind, const char* kinds) {
    long long i = 0;
    const auto r = std::from_chars(text.data(), text.data() + text.size(), i);
    if (r.ec != std::errc() || r.ptr != text.data() + text.size() || i == 0) {
        fail(file, line, "face: bad " + std::string(kind) + " index '" + std::string(text) + "'");
    }
    const long long resolved = i > 0 ? i : count + i + 1;
    if (resolved < 1 || resolved > count) {
        fail(file, line,
             "face refers to " + std::string(kind) + " " + std::to_string(i) + ", but " +
                 std::to_string(count) + " " + (count == 1 ? kind : kinds) +
                 (count == 1 ? " is" : " are") + " defined before it");
    }
}

// Checks every statement the renderer relies on, with the line of the first problem.
void prescan(const std::string& file, const std::string& text) {
    long long nv = 0, nvt = 0, nvn = 0;
    int line = 0;
    std::size_t pos = 0;
    while (pos < text.size()) {
        std::size_t end = text.find('\n', pos);
        if (end == std::string::npos) {
            end = text.size();
        }
        std::string_view s(text.data() + pos, end - pos);
        pos = end + 1;
        ++line;
        if (!s.empty() && s.back() == '\r') {
            s.remove_suffix(1);
        }
        const std::size_t hash = s.find('#');
        if (hash != std::string_view::npos) {
            s = s.substr(0, hash);
        }
        const std::vector<std::string_view> w = splitWords(s);
        if (w.empty()) {
            continue;
        }
        const std::string_view cmd = w[0];
        if (cmd == "v") {
            checkNumbers(file, line, w, {3, 4, 6, 7}, "vertex"); // x y z [w] or x y z r g b
            ++nv;
        } else if (cmd == "vt") {
            checkNumbers(file, line, w, {1, 2, 3}, "texture coordinate");
            ++nvt;
        } else if (cmd == "vn") {
            checkNumbers(file, line, w, {3}, "normal");
            ++nvn;
        } else if (cmd == "f") {
            if (w.size() < 4) {
                fail(file, line,
                     "face: needs at least 3 vertices, got " + std::to_string(w.size() - 1));
            }
            for (std::size_t k = 1; k < w.size(); ++k) {
                const std::string_view ref = w[k];
                const std::size_t s1 = ref.find('/');
                checkIndex(file, line, ref.substr(0, s1), nv, "vertex", "vertices");
                if (s1 == std::string_view::npos) {
                    continue;
                }
                const std::size_t s2 = ref.find('/', s1 + 1);
                const std::string_view vt = ref.substr(
                    s1 + 1, s2 == std::string_view::npos ? std::string_view::npos : s2 - s1 - 1);
                if (!vt.empty()) {
                    checkIndex(file, line, vt, nvt, "texture coordinate", "texture coordinates");
                }
                if (s2 != std::string_view::npos) {
                    checkIndex(file, line, ref.substr(s2 + 1), nvn, "normal", "normals");
                }
            }
        } else if (cmd == "vp" || cmd == "l" || cmd == "p" || cmd == "g" || cmd == "o" ||
                   cmd == "s" || cmd == "usemtl" || cmd == "mtllib") {
            continue; // accepted and not needed (materials come from the scene file)
        } else {
            fail(file, line, "unknown statement '" + std::string(cmd) + "'");
        }
    }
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

Mesh loadObj(const std::string& path, const Transform& xf, int material) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        fail(path, 0, "cannot open OBJ file");
    }
    std::ostringstream bytes;
    bytes << in.rdbuf();
    const std::string text = bytes.str();
    prescan(path, text);

    tinyobj::ObjReaderConfig config;
    config.triangulate = true;
    config.vertex_color = false;
    tinyobj::ObjReader reader;
    if (!reader.ParseFromString(text, "", config)) {
        std::string msg = reader.Error();
        // tinyobjloader writes "... line 12.)" or "line: 12": take the digits after "line".
        int line = 0;
        const std::size_t at = msg.find("line");
        if (at != std::string::npos) {
            std::size_t p = msg.find_first_of("0123456789", at);
            while (p != std::string::npos && p < msg.size() && msg[p] >= '0' && msg[p] <= '9') {
                line = line * 10 + (msg[p] - '0');
                ++p;
            }
        }
        msg = msg.substr(0, msg.find('\n'));
        fail(path, line, msg.empty() ? "cannot parse OBJ file" : msg);
    }
    const tinyobj::attrib_t& attrib = reader.GetAttrib();
    for (const tinyobj::real_t x : attrib.vertices) {
        if (!std::isfinite(x)) {
            fail(path, 0, "non-finite vertex position");
        }
    }

    std::size_t triangles = 0;
    for (const tinyobj::shape_t& shape : reader.GetShapes()) {
        triangles += shape.mesh.num_face_vertices.size();
    }
    if (triangles == 0) {
        fail(path, 0, "no triangles");
    }
    if (triangles > kMaxTriangles) {
        fail(path, 0, "too many triangles (" + std::to_string(triangles) + " > 16000000)");
    }

    const auto position = [&](int v) {
        const auto b = static_cast<std::size_t>(v) * 3;
        return DVec3(attrib.vertices[b], attrib.vertices[b + 1], attrib.vertices[b + 2]);
    };
    // Area-weighted face normals per position, for corners without a normal.
    std::vector<DVec3> faceNormalSum(attrib.vertices.size() / 3, DVec3(0.0));
    bool anyUv = false;
    for (const tinyobj::shape_t& shape : reader.GetShapes()) {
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
    std::unordered_map<CornerKey, std::uint32_t, CornerHash> corners;
    mesh.indices.reserve(triangles * 3);
    for (const tinyobj::shape_t& shape : reader.GetShapes()) {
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
                }
                mesh.normals.push_back(
                    Vec3(glm::dot(n, n) > 0.0 ? glm::normalize(n) : DVec3(0.0, 1.0, 0.0)));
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
    detail::transformMesh(mesh, xf);
    computeTangents(mesh); // in world space, from the transformed positions and normals
    return mesh;
}

} // namespace sandref

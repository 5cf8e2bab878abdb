// glTF 2.0 meshes through tinygltf (docs/scene-format.md, "Meshes"; docs/export.md).
//
// tinygltf parses the JSON (and the GLB container) and resolves the buffers; everything the
// renderer reads is then checked here on its own terms before one element is read: accessor
// types, buffer view and buffer bounds, strides, index ranges, NaN/Inf, unit normals and
// tangent handedness. Files are reached only through the callbacks below (bounded reads, no
// shell expansion of paths, nothing written).
#include <cmath>
#include <cstring>
#include <filesystem>
#include <set>

#include <glm/gtc/quaternion.hpp>
#include <tiny_gltf.h>

#include "mesh_internal.h"
#include "sandref/core/error.h"
#include "sandref/core/files.h"
#include "sandref/mesh/mesh.h"

namespace sandref {
namespace {

constexpr std::size_t kMaxGltfBytes = std::size_t{256} << 20; // each file, buffers included
constexpr std::size_t kMaxVertices = 16'000'000;
constexpr std::size_t kMaxTriangles = 16'000'000;
constexpr int kMaxNodeDepth = 64;
constexpr std::size_t kMaxNodeVisits = 100'000; // a node may be shared, so visits can multiply
constexpr float kUnitTolerance = 1e-3f;         // |length - 1| allowed of a NORMAL / TANGENT.xyz

[[noreturn]] void fail(const std::string& file, const std::string& where, const std::string& what) {
    throw InputError(formatInputError(file, 0, where, what));
}

// tinygltf's file access: a bounded read of the named file, no path expansion, no writes.
bool fileExists(const std::string& path, void*) {
    std::error_code ec;
    return std::filesystem::is_regular_file(path, ec);
}
std::string expandPath(const std::string& path, void*) {
    return path;
}
bool readWhole(std::vector<unsigned char>* out, std::string* err, const std::string& path, void*) {
    const FileBytes f = readFileBounded(path, kMaxGltfBytes, /*regularOnly=*/true);
    if (!f.problem.empty() || f.tooLarge) {
        *err = path + ": " + (f.tooLarge ? "file too large" : f.problem);
        return false;
    }
    out->assign(f.bytes.begin(), f.bytes.end());
    return true;
}
bool writeWhole(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    *err = "writing is not supported";
    return false;
}

const char* typeName(int type) {
    switch (type) {
    case TINYGLTF_TYPE_SCALAR: return "SCALAR";
    case TINYGLTF_TYPE_VEC2: return "VEC2";
    case TINYGLTF_TYPE_VEC3: return "VEC3";
    case TINYGLTF_TYPE_VEC4: return "VEC4";
    default: return "a matrix type";
    }
}

const char* componentName(int c) {
    switch (c) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return "FLOAT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return "UNSIGNED_BYTE";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return "UNSIGNED_SHORT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return "UNSIGNED_INT";
    default: return "another component type";
    }
}

class Reader {
public:
    Reader(const tinygltf::Model& model, std::string file) : m_(model), file_(std::move(file)) {}

    // The accessor `index` as `count` x `components` bytes of `elem` bytes each, checked
    // against its buffer view and buffer; returns the first element's address and the stride.
    struct View {
        const unsigned char* data = nullptr;
        std::size_t count = 0, stride = 0;
    };
    View accessor(int index, const std::string& where, int type, bool indices) const {
        const std::string at = where + " (accessor " + std::to_string(index) + ")";
        if (index < 0 || static_cast<std::size_t>(index) >= m_.accessors.size()) {
            fail(file_, where,
                 "accessor " + std::to_string(index) + " does not exist (the file has " +
                     std::to_string(m_.accessors.size()) + ")");
        }
        const tinygltf::Accessor& a = m_.accessors[static_cast<std::size_t>(index)];
        if (a.sparse.isSparse) {
            fail(file_, at, "sparse accessors are not supported");
        }
        const bool componentOk =
            indices ? (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                       a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
                       a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
                    : a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT && !a.normalized;
        if (a.type != type || !componentOk) {
            fail(file_, at,
                 std::string("expected ") + typeName(type) + " of " +
                     (indices ? "UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT" : "FLOAT") +
                     ", got " + typeName(a.type) + " of " + componentName(a.componentType) +
                     (a.normalized ? " (normalized)" : ""));
        }
        if (a.bufferView < 0 || static_cast<std::size_t>(a.bufferView) >= m_.bufferViews.size()) {
            fail(file_, at, "no buffer view (bufferView " + std::to_string(a.bufferView) + ")");
        }
        const tinygltf::BufferView& bv = m_.bufferViews[static_cast<std::size_t>(a.bufferView)];
        if (bv.buffer < 0 || static_cast<std::size_t>(bv.buffer) >= m_.buffers.size()) {
            fail(file_, at, "buffer view " + std::to_string(a.bufferView) + " has no buffer");
        }
        const std::vector<unsigned char>& buf =
            m_.buffers[static_cast<std::size_t>(bv.buffer)].data;
        const std::size_t comps = type == TINYGLTF_TYPE_SCALAR ? 1
                                  : type == TINYGLTF_TYPE_VEC2 ? 2
                                  : type == TINYGLTF_TYPE_VEC3 ? 3
                                                               : 4;
        const std::size_t elem = comps * static_cast<std::size_t>(tinygltf::GetComponentSizeInBytes(
                                             static_cast<std::uint32_t>(a.componentType)));
        const std::size_t stride = bv.byteStride == 0 ? elem : bv.byteStride;
        if (stride < elem || stride > 252) {
            fail(file_, at,
                 "byte stride " + std::to_string(bv.byteStride) + " is below the element size " +
                     std::to_string(elem) + " or above 252");
        }
        if (a.count > kMaxVertices * 3) {
            fail(file_, at, "more than " + std::to_string(kMaxVertices * 3) + " elements");
        }
        if (bv.byteOffset > buf.size() || bv.byteLength > buf.size() - bv.byteOffset) {
            fail(file_, at,
                 "buffer view " + std::to_string(a.bufferView) + " (offset " +
                     std::to_string(bv.byteOffset) + ", length " + std::to_string(bv.byteLength) +
                     ") lies outside its buffer of " + std::to_string(buf.size()) + " bytes");
        }
        const std::size_t need = a.count == 0 ? 0 : (a.count - 1) * stride + elem;
        if (a.byteOffset > bv.byteLength || need > bv.byteLength - a.byteOffset) {
            fail(file_, at,
                 std::to_string(a.count) + " elements from offset " + std::to_string(a.byteOffset) +
                     " need " + std::to_string(need) + " bytes, but buffer view " +
                     std::to_string(a.bufferView) + " has " + std::to_string(bv.byteLength));
        }
        return {buf.data() + bv.byteOffset + a.byteOffset, a.count, stride};
    }

    template <int N>
    std::vector<glm::vec<N, float>> floats(int index, const std::string& where) const {
        const int type = N == 2   ? TINYGLTF_TYPE_VEC2
                         : N == 3 ? TINYGLTF_TYPE_VEC3
                                  : TINYGLTF_TYPE_VEC4;
        const View v = accessor(index, where, type, false);
        std::vector<glm::vec<N, float>> out(v.count);
        for (std::size_t i = 0; i < v.count; ++i) {
            std::memcpy(&out[i], v.data + i * v.stride, sizeof(float) * N);
            for (int c = 0; c < N; ++c) {
                if (!std::isfinite(out[i][c])) {
                    fail(file_, where,
                         "element " + std::to_string(i) + ", component " + std::to_string(c) +
                             " is not finite");
                }
            }
        }
        return out;
    }

    std::vector<std::uint32_t> indices(int index, const std::string& where) const {
        const View v = accessor(index, where, TINYGLTF_TYPE_SCALAR, true);
        const int ct = m_.accessors[static_cast<std::size_t>(index)].componentType;
        std::vector<std::uint32_t> out(v.count);
        for (std::size_t i = 0; i < v.count; ++i) {
            const unsigned char* p = v.data + i * v.stride;
            if (ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) {
                out[i] = *p;
            } else if (ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
                std::uint16_t s;
                std::memcpy(&s, p, 2);
                out[i] = s;
            } else {
                std::memcpy(&out[i], p, 4);
            }
        }
        return out;
    }

    // One primitive as a mesh in the file's own space.
    Mesh primitive(const tinygltf::Primitive& prim, const std::string& where) const {
        if (prim.mode != -1 && prim.mode != TINYGLTF_MODE_TRIANGLES) {
            fail(file_, where + ".mode",
                 "mode " + std::to_string(prim.mode) + " is not TRIANGLES (4)");
        }
        const auto attr = [&](const char* name) {
            const auto it = prim.attributes.find(name);
            return it == prim.attributes.end() ? -1 : it->second;
        };
        const std::string at = where + ".attributes.";
        if (attr("POSITION") < 0) {
            fail(file_, at + "POSITION", "missing (every primitive needs positions)");
        }
        Mesh mesh;
        mesh.positions = floats<3>(attr("POSITION"), at + "POSITION");
        const std::size_t n = mesh.positions.size();
        const auto sameCount = [&](std::size_t count, const char* name) {
            if (count != n) {
                fail(file_, at + name,
                     std::to_string(count) + " elements, but POSITION has " + std::to_string(n));
            }
        };
        if (attr("NORMAL") >= 0) {
            mesh.normals = floats<3>(attr("NORMAL"), at + "NORMAL");
            sameCount(mesh.normals.size(), "NORMAL");
            for (std::size_t i = 0; i < n; ++i) {
                const float len = glm::length(mesh.normals[i]);
                if (!(std::abs(len - 1.0f) <= kUnitTolerance)) {
                    fail(file_, at + "NORMAL",
                         "element " + std::to_string(i) + " has length " + std::to_string(len) +
                             " (normals must be unit length)");
                }
            }
        }
        if (attr("TEXCOORD_0") >= 0) {
            mesh.uvs = floats<2>(attr("TEXCOORD_0"), at + "TEXCOORD_0");
            sameCount(mesh.uvs.size(), "TEXCOORD_0");
        }
        if (attr("TANGENT") >= 0) {
            mesh.tangents = floats<4>(attr("TANGENT"), at + "TANGENT");
            sameCount(mesh.tangents.size(), "TANGENT");
            for (std::size_t i = 0; i < n; ++i) {
                const Vec4 t = mesh.tangents[i];
                if (!(std::abs(glm::length(Vec3(t)) - 1.0f) <= kUnitTolerance) ||
                    (t.w != 1.0f && t.w != -1.0f)) {
                    fail(file_, at + "TANGENT",
                         "element " + std::to_string(i) +
                             " is not a unit xyz with w = 1 or -1 (glTF tangents)");
                }
            }
        }
        if (prim.indices >= 0) {
            mesh.indices = indices(prim.indices, where + ".indices");
        } else {
            mesh.indices.resize(n);
            for (std::size_t i = 0; i < n; ++i) {
                mesh.indices[i] = static_cast<std::uint32_t>(i);
            }
        }
        if (mesh.indices.size() % 3 != 0) {
            fail(file_, where + (prim.indices >= 0 ? ".indices" : ".attributes.POSITION"),
                 std::to_string(mesh.indices.size()) + " vertices do not make whole triangles");
        }
        for (std::size_t i = 0; i < mesh.indices.size(); ++i) {
            if (mesh.indices[i] >= n) {
                fail(file_, where + ".indices",
                     "index " + std::to_string(i) + " is " + std::to_string(mesh.indices[i]) +
                         ", but there are " + std::to_string(n) + " vertices");
            }
        }
        if (mesh.normals.empty()) {
            mesh.normals = detail::faceNormals(mesh);
        }
        return mesh;
    }

    const tinygltf::Model& model() const { return m_; }
    const std::string& file() const { return file_; }

private:
    const tinygltf::Model& m_;
    std::string file_;
};

// A node's local matrix: `matrix` (column-major) or T * R * S.
DMat4 nodeMatrix(const tinygltf::Node& node) {
    if (node.matrix.size() == 16) {
        DMat4 m;
        for (int c = 0; c < 4; ++c) {
            for (int r = 0; r < 4; ++r) {
                m[c][r] = node.matrix[static_cast<std::size_t>(c * 4 + r)];
            }
        }
        return m;
    }
    DMat4 t(1.0), r(1.0), s(1.0);
    if (node.translation.size() == 3) {
        t[3] = DVec4(node.translation[0], node.translation[1], node.translation[2], 1.0);
    }
    if (node.rotation.size() == 4) {
        r = glm::mat4_cast(
            glm::dquat(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]));
    }
    if (node.scale.size() == 3) {
        s[0][0] = node.scale[0];
        s[1][1] = node.scale[1];
        s[2][2] = node.scale[2];
    }
    return t * r * s;
}

bool finiteMatrix(const DMat4& m) {
    for (int c = 0; c < 4; ++c) {
        for (int r = 0; r < 4; ++r) {
            if (!std::isfinite(m[c][r])) {
                return false;
            }
        }
    }
    return true;
}

void append(Mesh& out, Mesh part, const DMat4& m, bool& allTangents) {
    if (m != DMat4(1.0)) { // the identity keeps the stored values bit for bit
        detail::transformMesh(part, m);
    }
    const std::size_t base = out.positions.size();
    out.positions.insert(out.positions.end(), part.positions.begin(), part.positions.end());
    out.normals.insert(out.normals.end(), part.normals.begin(), part.normals.end());
    if (!part.uvs.empty() || !out.uvs.empty()) {
        out.uvs.resize(base, Vec2(0.0f)); // earlier parts without uvs read (0, 0)
        if (part.uvs.empty()) {
            part.uvs.resize(part.positions.size(), Vec2(0.0f));
        }
        out.uvs.insert(out.uvs.end(), part.uvs.begin(), part.uvs.end());
    }
    allTangents = allTangents && part.tangents.size() == part.positions.size();
    if (allTangents) {
        out.tangents.insert(out.tangents.end(), part.tangents.begin(), part.tangents.end());
    }
    for (const std::uint32_t i : part.indices) {
        out.indices.push_back(static_cast<std::uint32_t>(base) + i);
    }
}

} // namespace

Mesh parseGltf(std::string_view bytes, const std::string& name, const std::string& baseDir,
               const Transform& xf, int material) {
    if (bytes.size() > kMaxGltfBytes) {
        fail(name, "",
             "file too large (" + std::to_string(bytes.size()) + " bytes > " +
                 std::to_string(kMaxGltfBytes) + ")");
    }
    tinygltf::TinyGLTF loader;
    loader.SetFsCallbacks({&fileExists, &expandPath, &readWhole, &writeWhole, nullptr});
    tinygltf::Model model;
    std::string err, warn;
    const bool binary = bytes.size() >= 4 && bytes.substr(0, 4) == "glTF";
    const bool ok =
        binary ? loader.LoadBinaryFromMemory(&model, &err, &warn,
                                             reinterpret_cast<const unsigned char*>(bytes.data()),
                                             static_cast<unsigned int>(bytes.size()), baseDir)
               : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(),
                                            static_cast<unsigned int>(bytes.size()), baseDir);
    if (!ok) {
        std::string msg = err.substr(0, err.find('\n'));
        fail(name, "",
             std::string("cannot read glTF file: ") +
                 (msg.empty() ? "tinygltf reports no reason" : "tinygltf: " + msg));
    }
    const Reader reader(model, name);
    Mesh out;
    out.material = material;
    bool allTangents = true;
    std::size_t triangles = 0;
    const DMat4 sceneMatrix = modelMatrix(xf);
    const auto addMesh = [&](int meshIndex, const DMat4& m, const std::string& where) {
        if (meshIndex < 0 || static_cast<std::size_t>(meshIndex) >= model.meshes.size()) {
            fail(name, where, "mesh " + std::to_string(meshIndex) + " does not exist");
        }
        const tinygltf::Mesh& gm = model.meshes[static_cast<std::size_t>(meshIndex)];
        for (std::size_t p = 0; p < gm.primitives.size(); ++p) {
            Mesh part =
                reader.primitive(gm.primitives[p], "meshes[" + std::to_string(meshIndex) +
                                                       "].primitives[" + std::to_string(p) + "]");
            triangles += part.triangleCount();
            if (triangles > kMaxTriangles ||
                out.positions.size() + part.positions.size() > kMaxVertices) {
                fail(name, where, "more than 16 million triangles or vertices");
            }
            append(out, std::move(part), m, allTangents);
        }
    };
    if (model.scenes.empty()) {
        for (std::size_t i = 0; i < model.meshes.size(); ++i) {
            addMesh(static_cast<int>(i), sceneMatrix, "meshes[" + std::to_string(i) + "]");
        }
    } else {
        const int si = model.defaultScene >= 0 ? model.defaultScene : 0;
        if (static_cast<std::size_t>(si) >= model.scenes.size()) {
            fail(name, "scene", "scene " + std::to_string(si) + " does not exist");
        }
        std::set<int> onPath;
        std::size_t visits = 0;
        const auto visit = [&](const auto& self, int node, const DMat4& parent, int depth) -> void {
            const std::string where = "nodes[" + std::to_string(node) + "]";
            if (node < 0 || static_cast<std::size_t>(node) >= model.nodes.size()) {
                fail(name, where, "node " + std::to_string(node) + " does not exist");
            }
            if (depth > kMaxNodeDepth || ++visits > kMaxNodeVisits || !onPath.insert(node).second) {
                fail(name, where,
                     "the node hierarchy has a cycle, is deeper than 64 or has more than "
                     "100000 node instances");
            }
            const tinygltf::Node& n = model.nodes[static_cast<std::size_t>(node)];
            const DMat4 m = parent * nodeMatrix(n);
            if (!finiteMatrix(m)) {
                fail(name, where, "its transform is not finite");
            }
            if (n.mesh >= 0) {
                addMesh(n.mesh, m, where);
            }
            for (const int child : n.children) {
                self(self, child, m, depth + 1);
            }
            onPath.erase(node);
        };
        for (const int node : model.scenes[static_cast<std::size_t>(si)].nodes) {
            visit(visit, node, sceneMatrix, 0);
        }
    }
    if (out.indices.empty()) {
        fail(name, "", "no triangles");
    }
    if (!allTangents) {
        out.tangents.clear(); // only some primitives have them: computed where needed
    }
    return out;
}

Mesh loadGltf(const std::string& path, const Transform& xf, int material) {
    const FileBytes f = readFileBounded(path, kMaxGltfBytes, /*regularOnly=*/true);
    if (!f.problem.empty()) {
        fail(path, "", "cannot read glTF file: " + f.problem);
    }
    if (f.tooLarge) {
        fail(path, "",
             "file too large (" + std::to_string(f.size) + " bytes > " +
                 std::to_string(kMaxGltfBytes) + ")");
    }
    return parseGltf(f.bytes, path, std::filesystem::path(path).parent_path().string(), xf,
                     material);
}

} // namespace sandref

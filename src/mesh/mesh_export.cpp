// Scene meshes as glTF 2.0 and OBJ files (mesh/mesh_export.h, docs/export.md).
#include "sandref/mesh/mesh_export.h"

#include <algorithm>
#include <array>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <sstream>

#include <tiny_gltf.h>

#include "mesh_internal.h"
#include "sandref/core/error.h"
#include "sandref/mesh/mesh.h"

namespace sandref {

std::string meshExportName(const Scene& scene, std::size_t i) {
    const std::string& n = scene.meshes[i].name;
    return n.empty() ? "mesh" + std::to_string(i) : n;
}

std::vector<ExportedMesh> exportedMeshes(const Scene& scene, const Geometry& geo) {
    std::vector<ExportedMesh> out;
    for (std::size_t d = 0; d < geo.draws.size(); ++d) {
        const raster::DrawRange& draw = geo.draws[d];
        const std::size_t i0 = static_cast<std::size_t>(draw.firstTriangle) * 3;
        const std::size_t i1 = i0 + static_cast<std::size_t>(draw.triangleCount) * 3;
        ExportedMesh m;
        m.name = meshExportName(scene, d);
        const Material& mat = scene.materials[static_cast<std::size_t>(scene.meshes[d].material)];
        m.material = mat.name;
        m.twoSided = mat.twoSided;
        m.albedo = mat.albedo;
        m.roughness = mat.roughness;
        m.metalness = mat.metalness;
        if (i0 == i1) {
            out.push_back(std::move(m));
            continue;
        }
        // buildGeometry appends each mesh's vertices as one run: its indices span [lo, hi].
        const auto [lo, hi] =
            std::minmax_element(geo.indices.begin() + static_cast<std::ptrdiff_t>(i0),
                                geo.indices.begin() + static_cast<std::ptrdiff_t>(i1));
        const std::size_t first = *lo, last = *hi;
        const auto slice = [&](const auto& v) {
            using T = typename std::decay_t<decltype(v)>::value_type;
            return std::vector<T>(v.begin() + static_cast<std::ptrdiff_t>(first),
                                  v.begin() + static_cast<std::ptrdiff_t>(last + 1));
        };
        m.positions = slice(geo.positions);
        m.normals = slice(geo.normals);
        m.uvs = slice(geo.uvs);
        if (!geo.tangents.empty()) {
            m.tangents = slice(geo.tangents);
            if (std::any_of(m.tangents.begin(), m.tangents.end(),
                            [](const Vec4& t) { return t.w == 0.0f; })) {
                m.tangents.clear(); // w = 0: this mesh has no UV frame
            }
        }
        m.indices.reserve(i1 - i0);
        for (std::size_t k = i0; k < i1; ++k) {
            m.indices.push_back(geo.indices[k] - static_cast<std::uint32_t>(first));
        }
        out.push_back(std::move(m));
    }
    return out;
}

namespace {

// Appends `count` elements of `bytesEach` bytes to the buffer as one buffer view and accessor.
int addAccessor(tinygltf::Model& model, const void* data, std::size_t count, std::size_t bytesEach,
                int type, int component, int target) {
    std::vector<unsigned char>& buf = model.buffers[0].data;
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = buf.size();
    view.byteLength = count * bytesEach;
    view.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    buf.insert(buf.end(), p, p + view.byteLength);
    model.bufferViews.push_back(view);
    tinygltf::Accessor acc;
    acc.bufferView = static_cast<int>(model.bufferViews.size()) - 1;
    acc.byteOffset = 0;
    acc.componentType = component;
    acc.count = count;
    acc.type = type;
    model.accessors.push_back(acc);
    return static_cast<int>(model.accessors.size()) - 1;
}

} // namespace

std::string gltfFileBytes(std::span<const ExportedMesh> meshes, bool binary) {
    tinygltf::Model model;
    model.asset.version = "2.0";
    model.asset.generator = std::string("sandref ") + SANDREF_VERSION + " export-mesh";
    model.buffers.emplace_back();
    model.scenes.emplace_back();
    model.defaultScene = 0;
    std::map<std::string, int> materials;
    for (const ExportedMesh& m : meshes) {
        auto [it, inserted] =
            materials.emplace(m.material, static_cast<int>(model.materials.size()));
        if (inserted) {
            tinygltf::Material mat;
            mat.name = m.material;
            mat.doubleSided = m.twoSided;
            mat.pbrMetallicRoughness.baseColorFactor = {static_cast<double>(m.albedo.x),
                                                        static_cast<double>(m.albedo.y),
                                                        static_cast<double>(m.albedo.z), 1.0};
            mat.pbrMetallicRoughness.roughnessFactor = static_cast<double>(m.roughness);
            mat.pbrMetallicRoughness.metallicFactor = static_cast<double>(m.metalness);
            model.materials.push_back(mat);
        }
        tinygltf::Primitive prim;
        prim.mode = TINYGLTF_MODE_TRIANGLES;
        prim.material = it->second;
        const std::size_t n = m.positions.size();
        const int pos = addAccessor(model, m.positions.data(), n, sizeof(Vec3), TINYGLTF_TYPE_VEC3,
                                    TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TARGET_ARRAY_BUFFER);
        Vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
        for (const Vec3& p : m.positions) {
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
        model.accessors[static_cast<std::size_t>(pos)].minValues = {
            static_cast<double>(lo.x), static_cast<double>(lo.y), static_cast<double>(lo.z)};
        model.accessors[static_cast<std::size_t>(pos)].maxValues = {
            static_cast<double>(hi.x), static_cast<double>(hi.y), static_cast<double>(hi.z)};
        prim.attributes["POSITION"] = pos;
        prim.attributes["NORMAL"] =
            addAccessor(model, m.normals.data(), n, sizeof(Vec3), TINYGLTF_TYPE_VEC3,
                        TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TARGET_ARRAY_BUFFER);
        prim.attributes["TEXCOORD_0"] =
            addAccessor(model, m.uvs.data(), n, sizeof(Vec2), TINYGLTF_TYPE_VEC2,
                        TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TARGET_ARRAY_BUFFER);
        if (!m.tangents.empty()) {
            prim.attributes["TANGENT"] =
                addAccessor(model, m.tangents.data(), n, sizeof(Vec4), TINYGLTF_TYPE_VEC4,
                            TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TARGET_ARRAY_BUFFER);
        }
        prim.indices = addAccessor(model, m.indices.data(), m.indices.size(), sizeof(std::uint32_t),
                                   TINYGLTF_TYPE_SCALAR, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                                   TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
        tinygltf::Mesh mesh;
        mesh.name = m.name;
        mesh.primitives.push_back(prim);
        model.meshes.push_back(mesh);
        tinygltf::Node node;
        node.name = m.name;
        node.mesh = static_cast<int>(model.meshes.size()) - 1;
        model.nodes.push_back(node);
        model.scenes[0].nodes.push_back(static_cast<int>(model.nodes.size()) - 1);
    }
    std::ostringstream os;
    tinygltf::TinyGLTF writer;
    if (!writer.WriteGltfSceneToStream(&model, os, /*prettyPrint=*/!binary, binary)) {
        throw RenderError("tinygltf could not serialise the glTF asset");
    }
    return os.str();
}

namespace {

std::string fmt(float x) {
    std::array<char, 32> b{};
    std::snprintf(b.data(), b.size(), "%.9g", static_cast<double>(x));
    return b.data();
}

[[noreturn]] void mismatch(const std::string& what, std::size_t i) {
    throw RenderError("the OBJ text does not read back exactly: " + what + " " + std::to_string(i) +
                      " differs (normals must be unit to float precision; export to .glb or "
                      ".gltf instead)");
}

} // namespace

std::string objFileText(std::span<const ExportedMesh> meshes) {
    std::string s = std::string("# sandref ") + SANDREF_VERSION +
                    " export-mesh: world space, metres, +Y up, counter-clockwise front faces,\n"
                    "# every float32 printed with 9 significant digits (exact).\n";
    std::size_t base = 1;
    for (const ExportedMesh& m : meshes) {
        s += "o " + m.name + "\nusemtl " + m.material + "\n";
        for (const Vec3& p : m.positions) {
            s += "v " + fmt(p.x) + " " + fmt(p.y) + " " + fmt(p.z) + "\n";
        }
        for (const Vec2& t : m.uvs) {
            s += "vt " + fmt(t.x) + " " + fmt(t.y) + "\n";
        }
        for (const Vec3& n : m.normals) {
            s += "vn " + fmt(n.x) + " " + fmt(n.y) + " " + fmt(n.z) + "\n";
        }
        for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3) {
            s += "f";
            for (std::size_t k = 0; k < 3; ++k) {
                const std::string i = std::to_string(base + m.indices[t + k]);
                s += " " + i + "/" + i + "/" + i;
            }
            s += "\n";
        }
        base += m.positions.size();
    }
    // Read it back: the loader numbers vertices in the order faces first use them.
    const Mesh back = parseObj(s, "exported OBJ", Transform{}, 0);
    std::vector<Vec3> pos, nrm;
    std::vector<Vec2> uv;
    std::vector<std::uint32_t> idx;
    std::vector<std::uint32_t> rank;
    for (const ExportedMesh& m : meshes) {
        rank.assign(m.positions.size(), 0xFFFFFFFFu);
        for (const std::uint32_t i : m.indices) {
            if (rank[i] == 0xFFFFFFFFu) {
                rank[i] = static_cast<std::uint32_t>(pos.size());
                pos.push_back(m.positions[i]);
                nrm.push_back(m.normals[i]);
                uv.push_back(m.uvs[i]);
            }
            idx.push_back(rank[i]);
        }
    }
    const auto same = [](const auto& a, const auto& b) {
        return a.size() == b.size() &&
               (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) == 0);
    };
    if (back.indices != idx) {
        mismatch("triangle index", 0);
    }
    if (!same(back.positions, pos)) {
        mismatch("position array of", pos.size());
    }
    if (!same(back.normals, nrm)) {
        mismatch("normal array of", nrm.size());
    }
    if (!same(back.uvs, uv)) {
        mismatch("uv array of", uv.size());
    }
    return s;
}

} // namespace sandref

// Scene meshes -> one Geometry (mesh/geometry.h).
#include "sandref/mesh/geometry.h"

#include <string>
#include <utility>

#include "sandref/core/error.h"

namespace sandref {

Mesh buildMesh(const MeshDesc& desc) {
    switch (desc.kind) {
    case MeshKind::HeightField:
        return buildHeightField(desc.heightField, desc.transform, desc.material);
    case MeshKind::Gltf: return loadGltf(desc.gltfPath, desc.transform, desc.material);
    case MeshKind::Obj: break;
    }
    return loadObj(desc.objPath, desc.transform, desc.material);
}

Geometry buildGeometry(const Scene& scene) {
    Geometry geo;
    for (const MeshDesc& desc : scene.meshes) {
        Mesh mesh = buildMesh(desc);
        if (mesh.tangents.empty() &&
            scene.materials[static_cast<std::size_t>(desc.material)].mapping == Mapping::MeshUV) {
            computeTangents(mesh); // UV tangents (spec §8.1) for a height field on meshUV
        }
        const auto base = static_cast<std::uint32_t>(geo.positions.size());
        const std::size_t n = mesh.positions.size();
        if (geo.positions.size() + n > 0xFFFFFFF0u) {
            throw InputError(scene.file + ": meshes: more than 2^32 vertices in total");
        }
        geo.positions.insert(geo.positions.end(), mesh.positions.begin(), mesh.positions.end());
        if (mesh.normals.size() == n) {
            geo.normals.insert(geo.normals.end(), mesh.normals.begin(), mesh.normals.end());
        } else {
            geo.normals.resize(geo.positions.size(), Vec3{0.0f, 1.0f, 0.0f});
        }
        if (mesh.tangents.size() == n) {
            geo.tangents.resize(base, Vec4{0.0f}); // earlier meshes: w = 0 marks "no frame"
            geo.tangents.insert(geo.tangents.end(), mesh.tangents.begin(), mesh.tangents.end());
        } else if (!geo.tangents.empty()) {
            geo.tangents.resize(geo.positions.size(), Vec4{0.0f});
        }
        if (mesh.uvs.size() == n) {
            geo.uvs.insert(geo.uvs.end(), mesh.uvs.begin(), mesh.uvs.end());
        } else {
            geo.uvs.resize(geo.positions.size(), Vec2{0.0f});
        }
        raster::DrawRange draw;
        draw.firstTriangle = static_cast<std::uint32_t>(geo.triangleCount());
        draw.triangleCount = static_cast<std::uint32_t>(mesh.triangleCount());
        draw.cull = scene.materials[static_cast<std::size_t>(desc.material)].twoSided
                        ? raster::CullMode::None
                        : raster::CullMode::Back;
        geo.indices.reserve(geo.indices.size() + mesh.indices.size());
        for (std::uint32_t idx : mesh.indices) {
            geo.indices.push_back(base + idx);
        }
        geo.triangleMaterial.insert(geo.triangleMaterial.end(), mesh.triangleCount(),
                                    static_cast<std::uint16_t>(desc.material));
        geo.draws.push_back(draw);
        if (!mesh.skipped.empty()) {
            geo.skipped.push_back({desc.objPath, std::move(mesh.skipped)});
        }
    }
    return geo;
}

std::string describeSkipped(const std::vector<Geometry::SkippedInFile>& skipped) {
    std::string out;
    for (const Geometry::SkippedInFile& f : skipped) {
        out += (out.empty() ? "" : "; ") + f.file + ":";
        bool first = true;
        for (const SkippedStatement& st : f.statements) {
            out += std::string(first ? " " : ", ") + st.statement + " " + std::to_string(st.count) +
                   (first ? " (first at line " : " (line ") + std::to_string(st.firstLine) + ")";
            first = false;
        }
    }
    return out;
}

} // namespace sandref

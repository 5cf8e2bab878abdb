// `sandref export-mesh`: every mesh of a scene as sandref rasterizes it, as glTF 2.0 or OBJ
// (docs/export.md).
#include <algorithm>
#include <filesystem>
#include <iostream>

#include "cli_common.h"
#include "sandref/core/error.h"
#include "sandref/core/output_files.h"
#include "sandref/core/parallel.h"
#include "sandref/mesh/geometry.h"
#include "sandref/mesh/mesh_export.h"

namespace sandref::cli {

namespace {

enum class MeshFormat { Glb, Gltf, Obj };

MeshFormat formatOf(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext == ".glb") {
        return MeshFormat::Glb;
    }
    if (ext == ".gltf") {
        return MeshFormat::Gltf;
    }
    if (ext == ".obj") {
        return MeshFormat::Obj;
    }
    throw InputError(path + ": unknown mesh file type '" + ext + "' (valid: .glb, .gltf, .obj)");
}

} // namespace

int runExportMesh(const SceneOptions& so, const std::string& out, const std::string& only) {
    const MeshFormat format = formatOf(out);
    checkOutputPath(out);
    const Scene scene = so.load(/*checkFrameMemory=*/false);
    const ThreadLimit limit(so.threads); // the height field is built in parallel
    std::vector<ExportedMesh> meshes = exportedMeshes(scene, buildGeometry(scene));
    if (!only.empty()) {
        std::string names;
        std::vector<ExportedMesh> kept;
        for (ExportedMesh& m : meshes) {
            names += (names.empty() ? "" : ", ") + m.name;
            if (m.name == only) {
                kept.push_back(std::move(m));
            }
        }
        if (kept.empty()) {
            throw InputError(scene.file + ": --mesh: no mesh is named '" + only +
                             "' (the scene's meshes: " + (names.empty() ? "none" : names) + ")");
        }
        meshes = std::move(kept);
    }
    if (meshes.empty()) {
        throw InputError(scene.file + ": meshes: the scene has no mesh to export");
    }
    const std::string bytes = format == MeshFormat::Obj
                                  ? objFileText(meshes)
                                  : gltfFileBytes(meshes, format == MeshFormat::Glb);
    OutputSet outs;
    writeFileChecked(outs.add(out), bytes, "mesh file");
    outs.commit();
    std::size_t triangles = 0;
    for (const ExportedMesh& m : meshes) {
        triangles += m.indices.size() / 3;
    }
    std::cout << "wrote " << out << " (" << meshes.size()
              << (meshes.size() == 1 ? " mesh, " : " meshes, ") << triangles << " triangles)\n";
    return kExitOk;
}

} // namespace sandref::cli

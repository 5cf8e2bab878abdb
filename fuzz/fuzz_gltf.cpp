// libFuzzer target for the glTF reader: the input is the whole .gltf or .glb file (no external
// buffers: the base folder is one that does not exist).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "mesh_check.h"
#include "sandref/core/error.h"
#include "sandref/mesh/mesh.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view bytes(reinterpret_cast<const char*>(data), size);
    sandref::Transform xf; // the identity: the path export-mesh files take
    try {
        sandref::fuzz::checkMesh(
            sandref::parseGltf(bytes, "fuzz.gltf", "/nonexistent-fuzz-dir", xf, 0));
    } catch (const sandref::InputError&) {
        // The documented answer to bad input; anything else escaping is a finding.
    } catch (const sandref::RenderError&) {
    }
    return 0;
}

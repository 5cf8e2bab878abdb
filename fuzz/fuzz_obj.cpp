// libFuzzer target for the OBJ reader: the input is the whole OBJ file.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "mesh_check.h"
#include "sandref/core/error.h"
#include "sandref/mesh/mesh.h"

namespace {

// The one place that hands the bytes to the reader: parseObj is loadObj after the file was read.
sandref::Mesh readObj(std::string_view bytes, const sandref::Transform& xf) {
    return sandref::parseObj(bytes, "fuzz.obj", xf, 0);
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view bytes(reinterpret_cast<const char*>(data), size);
    // A non-trivial transform, so the world-space and tangent code sees scaled, rotated data.
    sandref::Transform xf;
    xf.translate = sandref::DVec3(1.0, -2.0, 0.5);
    xf.rotateDeg = sandref::DVec3(10.0, 20.0, 30.0);
    xf.scale = sandref::DVec3(2.0, 0.5, 1.0);
    try {
        sandref::fuzz::checkMesh(readObj(bytes, xf));
    } catch (const sandref::InputError&) {
        // The documented answer to bad input; anything else escaping is a finding.
    } catch (const sandref::RenderError&) {
    }
    return 0;
}

// The passes of the GL port's frame (gl/renderer.h), one function each, which renderGl calls
// in this order and times: the host preparation through the reference's modules, the upload,
// the geometry pass into the G-buffer targets, the lighting pass, bloom and Compose/Copy, and
// the read-back into the reference's frame layout. Each pass reads the targets of the ones
// before it; every GL object lives in the frame's Objects.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <epoxy/gl.h>

#include "gl_objects.h"
#include "sandref/gl/renderer.h"
#include "sandref/gl/textures.h"
#include "sandref/mesh/geometry.h"
#include "sandref/passes/camera.h"
#include "sandref/scene/needs.h"
#include "sandref/texture/texture_set.h"

namespace sandref::gl {

// The host side: exactly the reference's geometry, textures and camera (renderer.cpp).
struct HostFrame {
    Geometry geo;
    FrameNeeds needs;
    TextureSet textures; // the scene's, or those of GlOptions::textureDir
    CameraSetup cam;
    std::vector<Vec4> clip; // clip positions, on the 24.8 grid with GlOptions::snappedAttributes
};
[[nodiscard]] HostFrame prepareHost(const Scene& scene, const GlOptions& opt);

// Uploads the vertex buffers and the textures (into `gpu`); returns the vertex array.
[[nodiscard]] GLuint uploadScene(Objects& obj, const HostFrame& host, GpuTextureSet& gpu);

// The G-buffer targets the geometry pass draws (pass_geometry.cpp; shaders/geometry.frag).
struct GeometryTargets {
    GLuint albedo = 0, normal = 0, surface = 0, geo = 0, mapping = 0, depth = 0;
    GLuint fbo = 0;
};
[[nodiscard]] GeometryTargets geometryPass(const Context& ctx, Objects& obj, const Scene& scene,
                                           const HostFrame& host, GLuint vao,
                                           const GpuTextureSet& gpu, const GlOptions& opt);

// The lighting pass's targets (pass_lighting.cpp; shaders/lighting.frag): beauty, the five
// layers and the world position it used.
struct LightingTargets {
    std::array<GLuint, 7> colour{};
    GLuint fbo = 0;
};
[[nodiscard]] LightingTargets lightingPass(const Context& ctx, Objects& obj, const Scene& scene,
                                           const HostFrame& host, const GeometryTargets& g,
                                           bool rowsDown);

// Bloom and Compose/Copy (pass_post.cpp); returns the framebuffer of the display (float) and
// sRGB (8-bit) targets.
[[nodiscard]] GLuint postPass(const Context& ctx, Objects& obj, const Scene& scene,
                              const LightingTargets& lit);

// Every target read back, rows top-down (readback.cpp).
struct ReadBack {
    std::array<std::vector<float>, 5> g; // the G-buffer's colour targets
    std::vector<float> depth;
    std::array<std::vector<float>, 7> lit;
    std::vector<float> display;
    std::vector<std::uint8_t> srgb;
};
[[nodiscard]] ReadBack readTargets(const GeometryTargets& g, const LightingTargets& lit,
                                   GLuint composeFbo, int width, int height, bool rowsDown);
// The targets in the reference's frame layout (GlFrame::frame).
void fillFrame(const Scene& scene, const HostFrame& host, const ReadBack& r, Frame& f);

} // namespace sandref::gl

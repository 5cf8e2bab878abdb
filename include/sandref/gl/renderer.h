// The GL port of sandref's pipeline: the same scene, geometry, textures and camera as
// `sandref render` (scene, mesh, texture and passes modules), rendered by a geometry pass into
// an RGBA32F G-buffer, a full-screen lighting pass and the Compose/Copy pass (shaders/), and
// read back into a passes::Frame so the reference's EXR writer names the channels.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sandref/gl/context.h"
#include "sandref/image/image_files.h"
#include "sandref/passes/frame.h"
#include "sandref/scene/scene.h"

namespace sandref::gl {

// Milliseconds per stage, each measured up to a glFinish.
struct GlTimes {
    double prepare = 0.0;  // geometry, textures and camera on the host (reference modules)
    double upload = 0.0;   // vertex buffers, textures and their checksums
    double geometry = 0.0; // geometry pass
    double lighting = 0.0; // lighting pass
    double post = 0.0;     // bloom and Compose/Copy
    double readback = 0.0; // glReadPixels of every target
    double total = 0.0;
};

// A frame rendered by the GL port.
// `frame` is laid out as the reference's: gbuffer (every plane, with the schema planes depth =
// windowDepth (1 where nothing is drawn), materialId (-1), sandMask and sparkle), layers (beauty,
// the enabled layer planes and position: the P_w the GL lighting pass used, 0 where nothing is
// drawn), display (Compose's or Copy's float output c5, linear, before encode8), srgb8, camera
// and stats.ms.total; passes/frame_output.h exrChannels names its channels as for
// `sandref render`.
struct GlFrame {
    Frame frame;
    GlTimes ms;
};

// Window conventions of the port. The defaults make llvmpipe's coverage equal the reference's
// (raster spec §4.2): with GL_UPPER_LEFT (glClipControl) window row 0 is the top of the
// picture, so the driver's top-left rule is top-left in image space, 2x2 quads pair the
// reference's rows, and glReadPixels returns the rows top-down. With GL_LOWER_LEFT the rows are
// flipped after the read-back.
struct GlOptions {
    bool upperLeftOrigin = true;
    bool frontFaceCcw = true; // front faces counter-clockwise in NDC (raster spec §1)
    // Attribute convention (spec §12.3): false uploads the clip positions as computed, and the
    // driver interpolates from them (llvmpipe: unsnapped, the reference's
    // render.interpolation = unsnapped); true moves them onto the 24.8 grid first, so the driver
    // interpolates from the snapped positions, the reference's default convention.
    bool snappedAttributes = false;
    // A folder written by `sandref textures` (manifest.json and the level files). When set, the
    // texels uploaded are read from its files (rows reversed to texture order and every level's
    // checksum checked against the manifest, texture/texture_io.h importTextures) instead of
    // the texture module's memory; each texture the frame needs must be there with the same
    // format and level sizes (InputError otherwise).
    std::string textureDir;
};

// Renders `scene` at scene.render.width x height on the current context. Throws InputError for
// bad scene input (as the reference does), RenderError for GL failures.
[[nodiscard]] GlFrame renderGl(const Context& ctx, const Scene& scene, const GlOptions& opt = {});

// The G-buffer EXR of --dump-gbuffer, in the channel schema of docs/relight.md: windowDepth,
// P.*, materialId, Nshade.*, albedo.*, roughness, metalness, sparkleValue, sandMask, A.
[[nodiscard]] std::vector<ExrChannel> gbufferChannels(const GlFrame& f);

} // namespace sandref::gl

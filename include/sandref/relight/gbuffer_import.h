// A stored G-buffer (an EXR that `sandref render` or a GPU port wrote) read into the view the
// lighting pass takes: channel names through a map checked against the schema
// (gbuffer_schema.h), a stored position or a depth in any of the conventions of
// gbuffer_conventions.h, normals in any encoding, rows either way up, half or float channels
// (docs/relight.md). The relight module's entry: `sandref relight` and `sandref probe
// --gbuffer` register its options (src/cli/gbuffer_options.h) and call it.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "sandref/core/buffer.h"
#include "sandref/passes/lighting.h"
#include "sandref/relight/gbuffer_conventions.h"
#include "sandref/scene/needs.h"
#include "sandref/scene/scene.h"

namespace sandref::relight {

struct GBufferImportOptions {
    std::string map;                       // --map OURS=THEIRS,... or a JSON file (as sandref diff)
    std::string normalEncoding = "signed"; // a NormalEncoding's name
    std::string depth = "window";          // a DepthConvention's name
    bool flipY = false;                    // the file's row 0 is the bottom of the picture
    std::string position = "auto";         // auto, stored or reconstruct
    bool geometryCheck = true;             // relight: compare with the scene's geometry
};

// The channels of a G-buffer file that relight reads (the schema's, under the file's names).
struct GBufferImage {
    std::string file; // the name used in messages
    int width = 0, height = 0;
    int x0 = 0, y0 = 0, fullWidth = 0, fullHeight = 0; // the window, as Image's
    std::vector<std::string> channels;                 // those read
    std::vector<std::string> fileChannels;             // every channel of the file
    Buffer<float> values; // width * height * channels.size(), pixel by pixel

    [[nodiscard]] std::size_t pixels() const noexcept {
        return static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    }
    // Index of the channel called `name` among those read, or -1.
    [[nodiscard]] int channelIndex(const std::string& name) const noexcept;
};

struct ImportedGBuffer {
    GBufferImage image;                  // the file's channels, rows top-down (unorm normals
                                         // decoded in place)
    std::vector<std::uint16_t> material; // per pixel; GBuffer::kNoMaterial = nothing drawn
    // Planes the file does not hold as such, 3 per pixel: the position computed from a depth
    // other than window depth, the normals decoded from an octahedral encoding.
    std::vector<float> position, normal;
    GBufferView view;            // points into image, material, position and normal
    bool storedPosition = false; // P from P.*; otherwise from the depth channel
    DepthConvention depth = DepthConvention::Window;
    NormalEncoding normals = NormalEncoding::Signed;
    int depthChannel = -1;               // the file's depth channel (index into image), or -1
    std::array<int, 3> normalChannels{}; // the file's Nshade.X, .Y, .Z (-1: absent)
    std::vector<std::string> read;       // the file's channels the view uses
    // "stored", "reconstructed" (window depth, the lighting pass's float chain) or
    // "reconstructed (--depth NAME)" (computed here in double).
    [[nodiscard]] std::string positionSource() const;
};

// The file read on its own (its size decides the render size, docs/relight.md): only the
// schema's channels are decoded. A float EXR is decoded by OpenEXR on the threads of the
// current ThreadLimit straight into the planes (OpenImageIO is not loaded); another file is read
// as `sandref diff` reads it, which also reports a file that cannot be read.
[[nodiscard]] GBufferImage readGBufferFile(const std::string& path,
                                           const GBufferImportOptions& opt);

// Builds the view of `image` for `scene` (whose render size must be the image's). Throws
// InputError "<file>: ..." naming the missing or bad channel when something the lighting pass
// needs is not there or not valid.
[[nodiscard]] ImportedGBuffer importGBuffer(GBufferImage image, const Scene& scene,
                                            const FrameNeeds& needs,
                                            const GBufferImportOptions& opt);

} // namespace sandref::relight

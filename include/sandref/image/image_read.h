// Reading image files of any format OpenImageIO knows (texture files, images to compare).
//
// OpenImageIO links a few hundred shared libraries whose loading and start-up cost ~0.5 s, more
// than a whole frame, so sandref does not link it: the reader lives in a plugin,
// libsandref_image_oiio.so, loaded the first time an image is read (docs/performance.md,
// "Start-up and output"). A render of a scene without texture files never loads it. The plugin
// is looked for in $SANDREF_PLUGIN_DIR, then beside the executable, then in the build folder
// it was built in.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <new>
#include <string>
#include <utility>
#include <vector>

namespace sandref {

enum class SampleType : std::uint8_t { UInt8, UInt16, Half, Float, Other };

// What an image file's header says.
struct ImageFileInfo {
    int width = 0; // of the pixels stored: an EXR's data window
    int height = 0;
    // Where they lie in the image's full (display) window, and its size: an EXR whose data
    // window is smaller than its display window (a region render, docs/regions.md) has them
    // differ from 0, 0, width, height.
    int x = 0, y = 0, fullWidth = 0, fullHeight = 0;
    int depth = 1;    // > 1 for volume images
    int channels = 0; // as stored
    std::vector<std::string> channelNames;
    SampleType stored = SampleType::Other; // the file's sample type
    bool floating = false;                 // stored as half or float
    bool multiPart = false;                // has more than one part (subimage)
};

struct ImageReadOptions {
    // Only the reader the file's extension names; otherwise OpenImageIO hands a file that reader
    // refuses to every other reader it has, some of which are not meant for hostile input.
    bool onlyNamedReader = true;
    // Keep the stored bytes of images with alpha exactly (no un-premultiplication).
    bool unassociatedAlpha = false;
    // Channels [0, min(stored, maxChannels)) are decoded.
    int maxChannels = 1 << 30;
    // UInt8, UInt16 or Float; Other: UInt8 for 8-bit files, Float for every other file.
    SampleType type = SampleType::Float;
};

// An allocator whose resize() leaves new bytes unwritten: the decoder overwrites every one, and
// a full-frame EXR of every layer is about 0.7 GB, whose zero fill alone would cost 0.3 s.
template <typename T>
struct UninitializedAllocator : std::allocator<T> {
    template <typename U>
    struct rebind {
        using other = UninitializedAllocator<U>;
    };
    UninitializedAllocator() = default;
    template <typename U>
    explicit UninitializedAllocator(const UninitializedAllocator<U>& /*other*/) noexcept {}
    template <typename U>
    void construct(U* p) noexcept {
        ::new (static_cast<void*>(p)) U;
    }
    template <typename U, typename... Args>
    void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
};

struct DecodedImage {
    ImageFileInfo info;
    SampleType type = SampleType::Float; // UInt8, UInt16 or Float
    int channels = 0;                    // decoded channels per pixel
    // width * height * channels samples, row-major, top row first, native endianness. Integer
    // samples as stored; integer files read as Float map onto [0, 1].
    std::vector<std::uint8_t, UninitializedAllocator<std::uint8_t>> data;
};

// Reads the header of `path`. Returns "" or the library's message.
[[nodiscard]] std::string readImageFileInfo(const std::string& path, bool onlyNamedReader,
                                            ImageFileInfo& info);

// Decodes `path`. `check` (optional) runs on the header before any pixel is decoded; a
// non-empty result stops there and is returned. Returns "" or the library's (or check's)
// message; errors the library leaves pending count as failures. Throws RenderError only when
// the reader plugin cannot be loaded.
[[nodiscard]] std::string
decodeImageFile(const std::string& path, const ImageReadOptions& options, DecodedImage& out,
                const std::function<std::string(const ImageFileInfo&)>& check = {});

// The plugin's entry points (image_read.cpp and the plugin only).
struct ImageReaderApi {
    int version = 1;
    std::string (*info)(const std::string& path, bool onlyNamedReader, ImageFileInfo& info);
    std::string (*decode)(const std::string& path, const ImageReadOptions& options,
                          DecodedImage& out,
                          const std::function<std::string(const ImageFileInfo&)>& check);
};

} // namespace sandref

// Exported by libsandref_image_oiio.so.
extern "C" const sandref::ImageReaderApi* sandref_image_reader_api_v1();

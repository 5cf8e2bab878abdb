// An image file's pixels as float values interleaved by pixel, with the file's channel names,
// row 0 at the top: any file OpenImageIO reads (docs/compare.md, "Inputs"). What `sandref diff`
// compares, the suite hashes and relight reads a G-buffer from when OpenEXR cannot.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace sandref {

struct Image {
    std::string file; // the name used in messages
    int width = 0, height = 0;
    // Where the pixels lie in the file's full frame and its size: an EXR whose data window is
    // not its display window (a region render, docs/regions.md) holds pixels (x0, y0) ..
    // (x0 + width, y0 + height) of a fullWidth x fullHeight frame. 0 x 0: the whole image.
    int x0 = 0, y0 = 0, fullWidth = 0, fullHeight = 0;
    std::vector<std::string> channels;
    std::vector<float> values; // width * height * channels.size(), pixel by pixel
    // The file stores integers (8- or 16-bit PNG, TIFF, ...): the values are display-encoded
    // (sRGB) in [0, 1], not linear radiance. Decides LDR-FLIP and the PSNR tone map.
    bool encoded = false;
    // Bits per sample of an integer file (8, 16, ...), 0 for a float file.
    int bits = 0;
    // Why the values are taken as linear or sRGB ("EXR: linear", "PNG sRGB chunk", ...).
    std::string encoding;
    // The EXR header's sandref:settings (the resolved scene as JSON), "" when absent.
    std::string settings;
    // Every channel the file has, in its order, when readImage was asked for some of them only
    // (then `channels` holds those it has); empty otherwise.
    std::vector<std::string> fileChannels;

    [[nodiscard]] std::size_t pixels() const noexcept {
        return static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    }
    // Index of the channel called `name`, or -1.
    [[nodiscard]] int channelIndex(const std::string& name) const noexcept;
    // Whether the image is part of a larger frame (a region's EXR).
    [[nodiscard]] bool isRegion() const noexcept {
        return (fullWidth > 0 && (fullWidth != width || fullHeight != height)) || x0 != 0 ||
               y0 != 0;
    }
};

// "pixels (x0, y0)-(x1, y1) of the W x H frame" for a region, else "the whole W x H image".
[[nodiscard]] std::string windowText(const Image& img);

// The value an integer sample `code` of `bits` bits (8 or 16) stands for: code / (2^bits - 1),
// rounded to float once. readImage gives integer files' samples as these values, and a float
// reference's display values are encoded to them (sandref diff), so codes compare exactly.
[[nodiscard]] inline float codeValue(double code, int bits) noexcept {
    const double top = bits == 16 ? 65535.0 : 255.0;
    return static_cast<float>(code / top);
}

// How an image's values are encoded, when its file does not say or says it wrongly.
enum class EncodingOverride : std::uint8_t { FromFile, Linear, Srgb };

// Reads the first (and only) part of `path`. Throws InputError "<path>: <reason>" when the file
// cannot be opened or decoded, has several parts or no pixels. The encoding (docs/compare.md,
// "Encodings"): a float file is linear; an integer file is sRGB unless its PNG gAMA chunk says
// 1.0 (linear) or `encoding` says otherwise; a gamma or ICC profile that is neither sRGB nor
// linear, or an override of a float file, is an InputError asking for --test-encoding.
// With `only`, a float EXR's channels not named there are not decoded (a G-buffer dump holds
// more than relight reads); other files are read whole.
[[nodiscard]] Image readImage(const std::string& path,
                              EncodingOverride encoding = EncodingOverride::FromFile,
                              const char* option = "--test-encoding",
                              const std::vector<std::string>* only = nullptr);

// Reverses the row order (an OpenGL readback has row 0 at the bottom).
void flipVertically(Image& img);

} // namespace sandref

// What an image file says about its values beyond its pixels: the string attributes of an EXR
// header (sandref's `sandref:settings`, the resolved scene), and the colour chunks of a PNG
// (sRGB, gAMA, iCCP) that tell display-encoded values from linear ones. Read with OpenEXR and
// libpng directly, header only, without loading OpenImageIO.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>

namespace sandref {

enum class ImageContainer : std::uint8_t { Exr, Png, Jpeg, Other };

struct ImageTags {
    ImageContainer container = ImageContainer::Other;
    std::map<std::string, std::string> exrStrings; // EXR: every string attribute
    // PNG: the colour chunks present.
    bool pngSrgb = false;
    std::optional<double> pngGamma; // gAMA's file gamma (1/2.2 for sRGB-like, 1 for linear)
    std::optional<std::string> pngIccName;
};

// Reads `path`'s header. Returns "" or the library's message (a file that is neither EXR nor
// PNG gives "" and container Other, or Jpeg by its signature).
[[nodiscard]] std::string readImageTags(const std::string& path, ImageTags& out);

} // namespace sandref

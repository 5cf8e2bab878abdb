// What the EXR readers of the image module share (exr_header.cpp, exr_read.cpp).
#pragma once

#include <string>
#include <vector>

namespace sandref {

// Y, BY and RY (and at most one more channel): a luminance-chroma image, which the OpenImageIO
// plugin presents as R, G, B, so sandref's own EXR reading leaves it to the plugin.
[[nodiscard]] bool isLuminanceChroma(const std::vector<std::string>& names);

} // namespace sandref

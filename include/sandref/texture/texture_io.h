// Texture files in and out (OpenImageIO).
#pragma once

#include <string>
#include <vector>

#include "sandref/texture/texture.h"

namespace sandref {

// Reads PNG/EXR/TIFF/...: 8-bit files become RGBA8 (bytes kept), others RGBA32F; builds a
// box-filtered mip chain (in linear space for sRGB data). Throws InputError naming the file.
[[nodiscard]] Texture loadTextureFile(const std::string& path, ColorSpace cs, bool mipmaps);

// Writes every level of every texture into dir (PNG for 8-bit, EXR for float, 16-bit PNG for
// RGBA16) with manifest.json listing names, formats, sizes, colour spaces and checksums.
void exportTextures(const std::vector<const Texture*>& textures, const std::string& dir);

} // namespace sandref

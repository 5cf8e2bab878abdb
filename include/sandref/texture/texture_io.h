// Texture files in and out (OpenImageIO).
#pragma once

#include <string>
#include <vector>

#include "sandref/texture/texture.h"

namespace sandref {

// Reads PNG/EXR/TIFF/...: 8-bit files become RGBA8 (bytes kept), others RGBA32F; builds a
// box-filtered mip chain (in linear space for sRGB data). Throws InputError naming the file,
// one line: "<file>: cannot read texture: <reason>", the reason in OpenImageIO's (or the format
// library's) words where it comes from them; nothing the libraries print reaches stderr.
// Refused: missing/empty/non-regular files, truncated PNGs, damaged or undecodable data,
// more than 16384 texels on a side or 2^28 samples (width x height x channels, checked from the
// header before allocating), volume images, NaN/Inf texels in float files (with their place).
// 1-3 channel files are expanded to RGBA: grey -> (g, g, g, 1), grey+alpha -> (g, g, g, a),
// RGB -> (r, g, b, 1); channels past the fourth are ignored. Row order: the file's top row
// becomes the last texture row, so v = 0 is the bottom of the image file (as OBJ/OpenGL).
// Alpha is read unassociated (PNG bytes are kept as stored, never premultiplied).
// The image formats a texture file may have, by extension (case-blind): the ones whose readers
// are fuzzed and kept for untrusted files. Anything else is refused before a decoder runs.
inline constexpr const char* kTextureFormats =
    "PNG, JPEG, OpenEXR, TGA, TIFF, Radiance HDR or BMP: .png .jpg .jpeg .exr .tga .tif .tiff .hdr "
    ".bmp";
[[nodiscard]] bool isTextureFileName(const std::string& path);

[[nodiscard]] Texture loadTextureFile(const std::string& path, ColorSpace cs, bool mipmaps);

// Writes every level of every texture into dir (PNG for 8-bit, EXR for float, 16-bit PNG for
// RGBA16) with manifest.json listing names, formats, sizes, colour spaces and checksums.
// Files are named <name>_mip<l>.<ext> (characters outside [A-Za-z0-9._-] in the name become
// '_'), rows written top-down (the loader's convention). All or nothing: every file goes to a
// temporary name first and they replace the old files together only when all were written
// (sandref/core/output_files.h). Creates dir if needed. Throws RenderError when a file cannot be
// written, InputError when two outputs would be the same file.
void exportTextures(const std::vector<const Texture*>& textures, const std::string& dir);

// Reads back what exportTextures wrote: every texture of dir/manifest.json with its exact
// format and all its levels, verifying each level's size and checksum against the manifest
// (the GPU side can load the same files). Throws InputError on any mismatch.
[[nodiscard]] std::vector<Texture> importTextures(const std::string& dir);

} // namespace sandref

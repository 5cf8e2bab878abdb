// Texture files in and out (OpenImageIO).
#pragma once

#include <string>
#include <vector>

#include "sandref/image/image_read.h"
#include "sandref/texture/params.h"
#include "sandref/texture/texture.h"

namespace sandref {

// Reads PNG/EXR/TIFF/...: 8-bit files become RGBA8 (bytes kept), others RGBA32F; builds a
// box-filtered mip chain (in linear space for sRGB data). Throws InputError naming the file,
// one line: "<file>: cannot read texture: <reason>", the reason in OpenImageIO's (or the format
// library's) words where it comes from them; nothing the libraries print reaches stderr.
// Refused: missing/empty/non-regular files, truncated PNGs, damaged or undecodable data,
// more than 16384 texels on a side (checked from the header before allocating; the memory a
// texture takes is the memory preflight's to judge, passes/memory.h), volume images, float
// texels that are NaN/Inf or beyond +-1e6, the bound of scene colours (with their place).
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

// The header of a texture file, for the memory preflight (passes/memory.h): the checks
// loadTextureFile makes before any library sees the file, then the header as OpenImageIO reads
// it, with nothing the libraries print reaching stderr. Returns "" or why not; the loader
// reports that file with its own message.
[[nodiscard]] std::string readTextureFileInfo(const std::string& path, ImageFileInfo& info);

// Where a texture is bound: a material's slot ("albedoTexture", "glitter", "sparkleMap",
// "detail.wavy", "detail.small") and the sampler state that slot samples it with.
struct TextureUse {
    std::string material;
    std::string slot;
    SamplerDesc sampler;
};

// A texture to export and every slot that uses it.
struct ExportedTexture {
    const Texture* texture = nullptr;
    std::vector<TextureUse> uses;
};

// The scene-file spellings of the sampler enums (docs/scene-format.md): "repeat",
// "clampToEdge", "mirroredRepeat"; "nearest", "bilinear", "trilinear", "nearestLod0".
[[nodiscard]] const char* wrapName(Wrap w) noexcept;
[[nodiscard]] const char* filterName(Filter f) noexcept;

// Writes every level of every texture into dir (PNG for 8-bit, EXR for float, 16-bit PNG for
// RGBA16) with manifest.json (version 2, docs/textures.md) listing names, formats, sizes,
// colour spaces, checksums, and each texture's uses with their sampler state. PNGs are tagged
// sRGB (sRGB, gAMA 1/2.2 and cHRM chunks) for sRGB textures and gAMA 1.0 for linear ones. Each
// texture also gets <name>_mips.exr: one tiled float EXR with the whole chain (OpenEXR
// MIPMAP_LEVELS, ROUND_DOWN, whose level sizes are the GL rule of mipLevelCount), holding the
// texels decoded as the sampler reads them (Texture::fetch), top row first like the PNGs.
// Files are named <name>_mip<l>.<ext> (characters outside [A-Za-z0-9._-] in the name become
// '_'; a second texture of the same name is <name>-2, then -3, ...), rows written top-down (the
// loader's convention). All or nothing: every file goes to a
// temporary name first and they replace the old files together only when all were written
// (sandref/core/output_files.h). Creates dir if needed. Throws RenderError when a file cannot be
// written, InputError when two outputs would be the same file.
void exportTextures(const std::vector<ExportedTexture>& textures, const std::string& dir);
// The same without uses (the manifest lists none).
void exportTextures(const std::vector<const Texture*>& textures, const std::string& dir);

// Reads back what exportTextures wrote: every texture of dir/manifest.json with its exact
// format and all its levels, verifying each level's size and checksum against the manifest
// (the GPU side can load the same files). Throws InputError on any mismatch.
[[nodiscard]] std::vector<Texture> importTextures(const std::string& dir);

} // namespace sandref

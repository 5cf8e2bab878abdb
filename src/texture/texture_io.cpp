// Texture files through OpenImageIO: loading with the v = 0 at the bottom convention, and the
// export of every mip level plus a JSON manifest (read back exactly by importTextures).
#include "sandref/texture/texture_io.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <string_view>
#include <system_error>

#include <nlohmann/json.hpp>

#include "sandref/core/error.h"
#include "sandref/core/output_files.h"
#include "sandref/image/image_files.h"
#include "sandref/image/image_read.h"

#include "image_checks.h"

namespace sandref {

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

// Float texels are bounded as scene colours are, to +-1e6: a texel of 3.4e38 is finite, but its
// first product in the shading overflows, and beauty, albedo and diffuse would hold Inf and NaN
// (docs/reliability.md, "OBJ and glTF files and textures").
constexpr float kMaxTexel = 1e6f;

std::string texelProblem(float v, int channel, int column, std::size_t row) {
    char value[32];
    std::snprintf(value, sizeof value, "%g", static_cast<double>(v));
    const std::string what = std::isfinite(v)
                                 ? std::string("value ") + value +
                                       " beyond the texel bound of +-1e6 (that of "
                                       "scene colours)"
                                 : std::string("non-finite value ") + (std::isnan(v) ? "nan"
                                                                       : v > 0       ? "inf"
                                                                                     : "-inf");
    return what + " in channel " + std::to_string(channel) + " of texel (" +
           std::to_string(column) + ", " + std::to_string(row) +
           ") (column, row from the top of the file)";
}

// Reads channels [0, min(nch, maxChannels)) as `want` (UInt8 / UInt16 / Float), or, for
// Other, as UInt8 for 8-bit files and Float otherwise. Throws InputError with what the libraries
// said; nothing they print reaches stderr.
DecodedImage readImage(const std::string& path, SampleType want, int maxChannels) {
    const std::uintmax_t fileBytes = detail::checkTextureFile(path);
    DecodedImage img;
    ImageReadOptions opt;
    opt.type = want;
    opt.maxChannels = maxChannels;
    opt.unassociatedAlpha = true; // keep PNG bytes exactly as stored
    std::string why, printed;
    {
        detail::StderrCapture capture;
        why = decodeImageFile(path, opt, img, [fileBytes](const ImageFileInfo& info) {
            return detail::checkTextureHeader(info, fileBytes);
        });
        printed = capture.finish();
    }
    if (!why.empty()) {
        detail::failTextureFile(path, detail::libraryMessage(why, printed));
    }
    return img;
}

} // namespace

std::string readTextureFileInfo(const std::string& path, ImageFileInfo& info) {
    try {
        (void)detail::checkTextureFile(path);
    } catch (const InputError& e) {
        return e.what();
    }
    const detail::StderrCapture capture; // a damaged file's libpng lines are the loader's to say
    return readImageFileInfo(path, /*onlyNamedReader=*/true, info);
}

namespace {

std::uint64_t fnv1a(const std::vector<std::uint8_t>& bytes) {
    return fnv1a64(bytes);
}

std::string hex64(std::uint64_t v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "0x%016llx", static_cast<unsigned long long>(v));
    return buf;
}

// A parameter value as JSON: integers stay integers; a value that is exactly a float is
// written with the float's shortest decimal form (0.003f as 0.003, not 0.0030000000260...).
Json paramJson(double v) {
    if (std::floor(v) == v && std::fabs(v) < 9007199254740992.0) { // 2^53: exact integers
        return Json(static_cast<long long>(v));
    }
    const float f = static_cast<float>(v);
    if (static_cast<double>(f) == v) {
        char buf[64];
        const auto r = std::to_chars(buf, buf + sizeof buf, f);
        return Json(std::strtod(std::string(buf, r.ptr).c_str(), nullptr));
    }
    return Json(v);
}

std::string safeName(const std::string& name) {
    std::string s = name.empty() ? "texture" : name;
    for (char& c : s) {
        const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                        (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '-';
        if (!ok) {
            c = '_';
        }
    }
    return s;
}

TexelFormat parseFormat(const std::string& s, const std::string& where) {
    for (TexelFormat f :
         {TexelFormat::R8, TexelFormat::RGBA8, TexelFormat::RGBA16, TexelFormat::RGBA32F}) {
        if (s == texelFormatName(f)) {
            return f;
        }
    }
    throw InputError(where + ": unknown texel format \"" + s + "\"");
}

// File <-> texture rows: texture row j is file row (h - 1 - j).
void copyFlipped(const std::uint8_t* src, std::uint8_t* dst, int h, std::size_t rowBytes) {
    for (int j = 0; j < h; ++j) {
        std::memcpy(dst + static_cast<std::size_t>(j) * rowBytes,
                    src + static_cast<std::size_t>(h - 1 - j) * rowBytes, rowBytes);
    }
}

// Writes one level to `file` (a temporary of the export's OutputSet); errors name `display`.
// 8- and 16-bit formats become PNG (tagged sRGB for sRGB textures), RGBA32F a float EXR.
void writeLevel(const TextureLevel& lv, const Texture& tex, const std::string& file,
                const std::string& display) {
    const std::size_t rowBytes =
        static_cast<std::size_t>(lv.width) * static_cast<std::size_t>(bytesPerTexel(tex.format));
    std::vector<std::uint8_t> buf(lv.bytes.size());
    copyFlipped(lv.bytes.data(), buf.data(), lv.height, rowBytes);
    if (tex.format == TexelFormat::RGBA32F) {
        const auto* px = reinterpret_cast<const float*>(buf.data());
        const ExrChannel ch[4] = {
            {"R", px, 4}, {"G", px + 1, 4}, {"B", px + 2, 4}, {"A", px + 3, 4}};
        writeExrFile(file, display, lv.width, lv.height, ch, {}, 1);
        return;
    }
    if (tex.format == TexelFormat::RGBA16) { // stored little-endian; the writer wants native
        for (std::size_t k = 0; k + 1 < buf.size(); k += 2) {
            const auto v = static_cast<std::uint16_t>(buf[k] | (buf[k + 1] << 8));
            std::memcpy(buf.data() + k, &v, 2);
        }
    }
    PngImage img;
    img.width = lv.width;
    img.height = lv.height;
    img.channels = tex.format == TexelFormat::R8 ? 1 : 4;
    img.bitDepth = tex.format == TexelFormat::RGBA16 ? 16 : 8;
    img.pixels = buf.data();
    img.srgb = tex.colorSpace == ColorSpace::SRGB;
    img.linear = !img.srgb;
    img.what = "texture";
    writePngFile(file, display, img);
}

// The whole chain as decoded floats in one tiled EXR (rows top-down, as the PNGs).
void writeMipExr(const Texture& tex, const std::string& file, const std::string& display) {
    std::vector<std::vector<float>> planes(tex.levels.size());
    std::vector<ExrMipLevel> levels(tex.levels.size());
    for (std::size_t l = 0; l < tex.levels.size(); ++l) {
        const int w = tex.levels[l].width, h = tex.levels[l].height;
        std::vector<float>& p = planes[l];
        p.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4);
        for (int y = 0; y < h; ++y) {
            for (int x = 0; x < w; ++x) {
                const Vec4 v = tex.fetch(static_cast<int>(l), x, h - 1 - y);
                const std::size_t o = (static_cast<std::size_t>(y) * static_cast<std::size_t>(w) +
                                       static_cast<std::size_t>(x)) *
                                      4;
                p[o] = v.x;
                p[o + 1] = v.y;
                p[o + 2] = v.z;
                p[o + 3] = v.w;
            }
        }
        levels[l] = {w, h, p.data()};
    }
    const ExrAttribute attrs[] = {
        {"sandref:texture", tex.name},
        {"sandref:colorSpace", std::string(colorSpaceName(tex.colorSpace))}};
    writeMipmappedExrFile(file, display, levels, attrs);
}

Json samplerJson(const SamplerDesc& sd) {
    return {{"wrapU", wrapName(sd.wrapU)},
            {"wrapV", wrapName(sd.wrapV)},
            {"filter", filterName(sd.filter)},
            {"maxAniso", sd.maxAniso},
            {"lodBias", paramJson(static_cast<double>(sd.lodBias))},
            {"subTexelBits", sd.subTexelBits},
            {"mipFractionBits", sd.mipFractionBits}};
}

} // namespace

const char* wrapName(Wrap w) noexcept {
    switch (w) {
    case Wrap::Repeat: return "repeat";
    case Wrap::ClampToEdge: return "clampToEdge";
    case Wrap::MirroredRepeat: return "mirroredRepeat";
    }
    return "?";
}

const char* filterName(Filter f) noexcept {
    switch (f) {
    case Filter::Nearest: return "nearest";
    case Filter::Bilinear: return "bilinear";
    case Filter::Trilinear: return "trilinear";
    case Filter::NearestLod0: return "nearestLod0";
    }
    return "?";
}

bool isTextureFileName(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    for (char& c : ext) {
        c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
    }
    static constexpr std::array<std::string_view, 9> kAllowed = {
        ".png", ".jpg", ".jpeg", ".exr", ".tga", ".tif", ".tiff", ".hdr", ".bmp"};
    return std::find(kAllowed.begin(), kAllowed.end(), ext) != kAllowed.end();
}

Texture loadTextureFile(const std::string& path, ColorSpace cs, bool mipmaps) {
    const DecodedImage img = readImage(path, SampleType::Other, 4);
    Texture tex;
    tex.name = fs::path(path).filename().string();
    tex.generator = "file";
    tex.colorSpace = cs;
    const bool is8 = img.type == SampleType::UInt8;
    tex.format = is8 ? TexelFormat::RGBA8 : TexelFormat::RGBA32F;
    const int w = img.info.width, h = img.info.height, nch = img.channels;
    TextureLevel lv;
    lv.width = w;
    lv.height = h;
    lv.bytes.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) *
                    static_cast<std::size_t>(bytesPerTexel(tex.format)));
    for (int j = 0; j < h; ++j) {
        const std::size_t fileRow = static_cast<std::size_t>(h - 1 - j); // v = 0 at the bottom
        for (int i = 0; i < w; ++i) {
            const std::size_t s =
                (fileRow * static_cast<std::size_t>(w) + static_cast<std::size_t>(i)) *
                static_cast<std::size_t>(nch);
            const std::size_t d = static_cast<std::size_t>(j) * static_cast<std::size_t>(w) +
                                  static_cast<std::size_t>(i);
            // Expansion to RGBA: grey -> (g, g, g, 1), grey+alpha -> (g, g, g, a), RGB -> a = 1.
            const int map[4] = {0, nch >= 3 ? 1 : 0, nch >= 3 ? 2 : 0,
                                nch == 2 ? 1 : (nch == 4 ? 3 : -1)};
            if (is8) {
                for (int c = 0; c < 4; ++c) {
                    lv.bytes[4 * d + static_cast<std::size_t>(c)] =
                        map[c] < 0 ? 255 : img.data[s + static_cast<std::size_t>(map[c])];
                }
            } else {
                float px[4];
                for (int c = 0; c < 4; ++c) {
                    if (map[c] < 0) {
                        px[c] = 1.0f;
                        continue;
                    }
                    std::memcpy(&px[c],
                                img.data.data() + 4 * (s + static_cast<std::size_t>(map[c])),
                                sizeof(float));
                    if (!(std::fabs(px[c]) <= kMaxTexel)) {
                        detail::failTextureFile(path, texelProblem(px[c], map[c], i, fileRow));
                    }
                }
                std::memcpy(lv.bytes.data() + 16 * d, px, sizeof px);
            }
        }
    }
    tex.levels.push_back(std::move(lv));
    if (mipmaps) {
        buildBoxMips(tex);
    }
    return tex;
}

void exportTextures(const std::vector<const Texture*>& textures, const std::string& dir) {
    std::vector<ExportedTexture> list;
    for (const Texture* t : textures) {
        list.push_back({t, {}});
    }
    exportTextures(list, dir);
}

void exportTextures(const std::vector<ExportedTexture>& textures, const std::string& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) {
        throw RenderError(dir + ": cannot create texture export folder: " + ec.message());
    }
    // All or nothing: every level and the manifest go to temporaries first and replace the old
    // files together (sandref/core/output_files.h).
    OutputSet outs;
    Json list = Json::array();
    std::set<std::string> used;
    for (const ExportedTexture& et : textures) {
        const Texture* tex = et.texture;
        if (tex == nullptr) {
            continue;
        }
        // Textures of one name (two glitter maps of different parameters) get "-2", "-3", ...
        // in their file names; the manifest's uses tell them apart.
        std::string base = safeName(tex->name);
        for (int k = 2; !used.insert(base).second; ++k) {
            base = safeName(tex->name) + "-" + std::to_string(k);
        }
        const char* ext = tex->format == TexelFormat::RGBA32F ? ".exr" : ".png";
        Json levels = Json::array();
        for (std::size_t l = 0; l < tex->levels.size(); ++l) {
            const TextureLevel& lv = tex->levels[l];
            const std::string file = base + "_mip" + std::to_string(l) + ext;
            const std::string target = (fs::path(dir) / file).string();
            writeLevel(lv, *tex, outs.add(target), target);
            levels.push_back({{"level", l},
                              {"file", file},
                              {"width", lv.width},
                              {"height", lv.height},
                              {"checksum", hex64(fnv1a(lv.bytes))}});
        }
        Json params = Json::object();
        for (const auto& [key, value] : tex->generatorParams) {
            params[key] = paramJson(value);
        }
        const std::string mipFile = base + "_mips.exr";
        const std::string mipTarget = (fs::path(dir) / mipFile).string();
        writeMipExr(*tex, outs.add(mipTarget), mipTarget);
        Json uses = Json::array();
        for (const TextureUse& u : et.uses) {
            uses.push_back(
                {{"material", u.material}, {"slot", u.slot}, {"sampler", samplerJson(u.sampler)}});
        }
        list.push_back({{"name", tex->name},
                        {"file", base},
                        {"format", texelFormatName(tex->format)},
                        {"colorSpace", colorSpaceName(tex->colorSpace)},
                        {"checksum", hex64(tex->checksum())},
                        {"generator", tex->generator},
                        {"parameters", params},
                        {"uses", uses},
                        {"mipmappedExr", mipFile},
                        {"levels", levels}});
    }
    const Json manifest = {
        {"format", "sandref-textures"},
        {"version", 2},
        {"rowOrder", "files store the top row first; texture row 0 (v in [0, 1/H)) is the "
                     "bottom row of the file"},
        {"checksum", "64-bit FNV-1a over the texel bytes in upload order: texture row 0 first, "
                     "as glTexImage2D reads them (RGBA16 little-endian)"},
        {"colorTags", "PNG levels of srgb textures carry the sRGB chunk (with gAMA 45455 and "
                      "cHRM), those of linear textures gAMA 100000 (1.0) only"},
        {"mipmappedExr", "per texture: one tiled RGBA float EXR, MIPMAP_LEVELS, ROUND_DOWN, the "
                         "levels of 'levels', texels decoded as the sampler reads them"},
        {"textures", list}};
    const std::string manifestPath = (fs::path(dir) / "manifest.json").string();
    writeFileChecked(outs.add(manifestPath), manifest.dump(2) + "\n", "texture manifest");
    outs.commit();
}

std::vector<Texture> importTextures(const std::string& dir) {
    const fs::path manifestPath = fs::path(dir) / "manifest.json";
    const std::string mp = manifestPath.string();
    std::ifstream f(manifestPath, std::ios::binary);
    if (!f) {
        throw InputError(mp + ": cannot open texture manifest");
    }
    std::vector<Texture> result;
    try {
        const Json manifest = Json::parse(f);
        const Json& list = manifest.at("textures");
        for (std::size_t t = 0; t < list.size(); ++t) {
            const Json& jt = list.at(t);
            const std::string where = mp + ": textures[" + std::to_string(t) + "]";
            Texture tex;
            tex.name = jt.at("name").get<std::string>();
            tex.format = parseFormat(jt.at("format").get<std::string>(), where);
            const std::string cs = jt.at("colorSpace").get<std::string>();
            if (cs != "linear" && cs != "srgb") {
                throw InputError(where + ": unknown colour space \"" + cs + "\"");
            }
            tex.colorSpace = cs == "srgb" ? ColorSpace::SRGB : ColorSpace::Linear;
            tex.generator = jt.value("generator", std::string());
            const Json params = jt.value("parameters", Json::object()); // kept alive for items()
            for (const auto& [key, value] : params.items()) {
                tex.generatorParams.emplace_back(key, value.get<double>());
            }
            const SampleType type = tex.format == TexelFormat::RGBA16    ? SampleType::UInt16
                                    : tex.format == TexelFormat::RGBA32F ? SampleType::Float
                                                                         : SampleType::UInt8;
            const int channels = tex.format == TexelFormat::R8 ? 1 : 4;
            for (const Json& jl : jt.at("levels")) {
                const std::string file =
                    (fs::path(dir) / jl.at("file").get<std::string>()).string();
                const DecodedImage img = readImage(file, type, channels);
                const int iw = img.info.width, ih = img.info.height;
                if (iw != jl.at("width").get<int>() || ih != jl.at("height").get<int>() ||
                    img.channels != channels) {
                    detail::failTextureFile(file,
                                            "size or channel count differs from the manifest");
                }
                TextureLevel lv;
                lv.width = iw;
                lv.height = ih;
                lv.bytes.resize(img.data.size());
                copyFlipped(img.data.data(), lv.bytes.data(), ih,
                            static_cast<std::size_t>(iw) *
                                static_cast<std::size_t>(bytesPerTexel(tex.format)));
                if (tex.format == TexelFormat::RGBA16) { // native uint16 -> little-endian bytes
                    for (std::size_t k = 0; k + 1 < lv.bytes.size(); k += 2) {
                        std::uint16_t v;
                        std::memcpy(&v, lv.bytes.data() + k, 2);
                        lv.bytes[k] = static_cast<std::uint8_t>(v & 0xFF);
                        lv.bytes[k + 1] = static_cast<std::uint8_t>(v >> 8);
                    }
                }
                if (hex64(fnv1a(lv.bytes)) != jl.at("checksum").get<std::string>()) {
                    detail::failTextureFile(file, "checksum differs from the manifest");
                }
                tex.levels.push_back(std::move(lv));
            }
            result.push_back(std::move(tex));
        }
    } catch (const Json::exception& e) {
        throw InputError(mp + ": invalid texture manifest: " + e.what());
    }
    return result;
}

} // namespace sandref

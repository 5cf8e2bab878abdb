// Texture files through OpenImageIO: loading with the v = 0 at the bottom convention, and the
// export of every mip level plus a JSON manifest (read back exactly by importTextures).
#include "sandref/texture/texture_io.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <system_error>

#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>

#include "sandref/core/error.h"
#include "sandref/core/output_files.h"
#include "sandref/image/image_write.h"

namespace sandref {

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

constexpr int kMaxTextureSide = 16384; // larger files are treated as corrupt input

[[noreturn]] void fail(const std::string& path, const std::string& why) {
    throw InputError(path + ": cannot read texture: " + (why.empty() ? "unknown error" : why));
}

std::string trimmed(std::string s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) {
        s.pop_back();
    }
    return s;
}

// One image file's pixels in its own channel count, rows as stored (top-down).
struct RawImage {
    int width = 0, height = 0, channels = 0;
    OIIO::TypeDesc type = OIIO::TypeDesc::UINT8;
    std::vector<std::uint8_t> data; // width * height * channels * type.size()
};

// Reads channels [0, min(nch, maxChannels)) as `want` (UINT8 / UINT16 / FLOAT), or, when
// `want` is UNKNOWN, as UINT8 for 8-bit files and FLOAT otherwise.
RawImage readImage(const std::string& path, OIIO::TypeDesc want, int maxChannels) {
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1); // keep PNG bytes exactly as stored
    auto in = OIIO::ImageInput::open(path, &config);
    if (!in) {
        fail(path, trimmed(OIIO::geterror()));
    }
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0) {
        fail(path, "empty image (" + std::to_string(spec.width) + "x" +
                       std::to_string(spec.height) + ", " + std::to_string(spec.nchannels) +
                       " channels)");
    }
    if (spec.width > kMaxTextureSide || spec.height > kMaxTextureSide || spec.depth > 1) {
        fail(path, "size " + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
                       " exceeds 16384 texels on a side");
    }
    RawImage img;
    img.width = spec.width;
    img.height = spec.height;
    img.channels = std::min(spec.nchannels, maxChannels);
    if (want == OIIO::TypeDesc::UNKNOWN) {
        want = spec.format == OIIO::TypeDesc::UINT8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::FLOAT;
    }
    img.type = want;
    img.data.resize(static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height) *
                    static_cast<std::size_t>(img.channels) * want.size());
    if (!in->read_image(0, 0, 0, img.channels, want, img.data.data())) {
        fail(path, trimmed(in->geterror()));
    }
    in->close();
    return img;
}

std::uint64_t fnv1a(const std::vector<std::uint8_t>& bytes) {
    Texture t;
    t.levels.push_back(TextureLevel{0, 0, bytes});
    return t.checksum();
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
void writeLevel(const TextureLevel& lv, const Texture& tex, const std::string& file,
                const std::string& display) {
    int channels = 4;
    OIIO::TypeDesc type = OIIO::TypeDesc::UINT8;
    switch (tex.format) {
    case TexelFormat::R8: channels = 1; break;
    case TexelFormat::RGBA8: break;
    case TexelFormat::RGBA16: type = OIIO::TypeDesc::UINT16; break;
    case TexelFormat::RGBA32F: type = OIIO::TypeDesc::FLOAT; break;
    }
    const std::size_t rowBytes =
        static_cast<std::size_t>(lv.width) * static_cast<std::size_t>(bytesPerTexel(tex.format));
    std::vector<std::uint8_t> buf(lv.bytes.size());
    copyFlipped(lv.bytes.data(), buf.data(), lv.height, rowBytes);
    if (tex.format == TexelFormat::RGBA16) { // stored little-endian; OIIO wants native uint16
        std::vector<std::uint16_t> native(buf.size() / 2);
        for (std::size_t k = 0; k < native.size(); ++k) {
            native[k] = static_cast<std::uint16_t>(buf[2 * k] | (buf[2 * k + 1] << 8));
        }
        std::memcpy(buf.data(), native.data(), buf.size());
    }
    OIIO::ImageSpec spec(lv.width, lv.height, channels, type);
    spec.attribute("oiio:UnassociatedAlpha", 1); // bytes as given, no un-premultiplication
    spec.attribute("oiio:ColorSpace", tex.colorSpace == ColorSpace::SRGB ? "sRGB" : "Linear");
    if (type == OIIO::TypeDesc::FLOAT) {
        spec.attribute("compression", "zip"); // lossless
    }
    writeImageChecked(file, display, "texture", spec, [&](OIIO::ImageOutput& out) {
        return out.write_image(type, buf.data());
    });
}

} // namespace

Texture loadTextureFile(const std::string& path, ColorSpace cs, bool mipmaps) {
    const RawImage img = readImage(path, OIIO::TypeDesc::UNKNOWN, 4);
    Texture tex;
    tex.name = fs::path(path).filename().string();
    tex.generator = "file";
    tex.colorSpace = cs;
    const bool is8 = img.type == OIIO::TypeDesc::UINT8;
    tex.format = is8 ? TexelFormat::RGBA8 : TexelFormat::RGBA32F;
    const int w = img.width, h = img.height, nch = img.channels;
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
                    if (!std::isfinite(px[c])) {
                        fail(path, "non-finite texel value at (" + std::to_string(i) + ", " +
                                       std::to_string(fileRow) + ") (file row, top = 0)");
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
    for (const Texture* tex : textures) {
        if (tex == nullptr) {
            continue;
        }
        const std::string base = safeName(tex->name);
        if (!used.insert(base).second) {
            throw RenderError(dir + ": two exported textures share the file name \"" + base + "\"");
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
        list.push_back({{"name", tex->name},
                        {"file", base},
                        {"format", texelFormatName(tex->format)},
                        {"colorSpace", colorSpaceName(tex->colorSpace)},
                        {"checksum", hex64(tex->checksum())},
                        {"generator", tex->generator},
                        {"parameters", params},
                        {"levels", levels}});
    }
    const Json manifest = {
        {"format", "sandref-textures"},
        {"version", 1},
        {"rowOrder", "files store the top row first; texture row 0 (v in [0, 1/H)) is the "
                     "bottom row of the file"},
        {"checksum", "64-bit FNV-1a over the texel bytes (RGBA16 little-endian)"},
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
            const OIIO::TypeDesc type = tex.format == TexelFormat::RGBA16 ? OIIO::TypeDesc::UINT16
                                        : tex.format == TexelFormat::RGBA32F
                                            ? OIIO::TypeDesc::FLOAT
                                            : OIIO::TypeDesc::UINT8;
            const int channels = tex.format == TexelFormat::R8 ? 1 : 4;
            for (const Json& jl : jt.at("levels")) {
                const std::string file =
                    (fs::path(dir) / jl.at("file").get<std::string>()).string();
                const RawImage img = readImage(file, type, channels);
                if (img.width != jl.at("width").get<int>() ||
                    img.height != jl.at("height").get<int>() || img.channels != channels) {
                    fail(file, "size or channel count differs from the manifest");
                }
                TextureLevel lv;
                lv.width = img.width;
                lv.height = img.height;
                lv.bytes.resize(img.data.size());
                copyFlipped(img.data.data(), lv.bytes.data(), img.height,
                            static_cast<std::size_t>(img.width) *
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
                    fail(file, "checksum differs from the manifest");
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

// libFuzzer target for the texture file reader (OpenImageIO underneath).
//
// Input layout: the first byte picks the file extension (low four bits), the colour space
// (bit 4) and whether mip levels are built (bit 5); the remaining bytes are the file. The
// reader chooses the image format from the extension, so the first byte steers the fuzzer to
// each format's reader in turn instead of leaving OpenImageIO to guess.
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>

#include "check.h"
#include "memfile.h"
#include "sandref/core/error.h"
#include "sandref/texture/texture_io.h"

namespace {

// Formats this OpenImageIO reads from plain bytes. Left out: readers that are slow to start
// (ffmpeg, raw, dicom, openvdb) and "null", which makes up images from the file name.
constexpr std::array<const char*, 16> kExtensions = {".png", ".exr", ".tga", ".hdr", ".jpg", ".tif",
                                                     ".bmp", ".ppm", ".dds", ".gif", ".psd", ".sgi",
                                                     ".ico", ".rla", ".iff", ".dpx"};

// A /proc/self/fd path has no extension, so each extension gets a symbolic link, made once
// in a private temporary folder, that points at the memfd; the folder is removed at exit.
class TextureFile {
public:
    TextureFile() {
        const char* tmp = std::getenv("TMPDIR");
        std::string dir = std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") +
                          "/sandref-fuzz-texture.XXXXXX";
        if (mkdtemp(dir.data()) == nullptr) {
            die("mkdtemp");
        }
        dir_ = dir;
        for (std::size_t k = 0; k < kExtensions.size(); ++k) {
            links_[k] = dir_ + "/fuzz" + kExtensions[k];
            if (symlink(file_.path().c_str(), links_[k].c_str()) != 0) {
                die("symlink");
            }
        }
    }
    ~TextureFile() {
        for (const std::string& l : links_) {
            unlink(l.c_str());
        }
        rmdir(dir_.c_str());
    }
    TextureFile(const TextureFile&) = delete;
    TextureFile& operator=(const TextureFile&) = delete;

    // Stores `bytes` and returns a path to them ending in extension number `k`.
    const std::string& write(std::string_view bytes, std::size_t k) {
        file_.write(bytes);
        return links_[k];
    }

private:
    [[noreturn]] static void die(const char* what) {
        std::fprintf(stderr, "fuzz harness: %s failed: %s\n", what, std::strerror(errno));
        std::abort();
    }

    sandref::fuzz::MemFile file_{"fuzz-texture"};
    std::string dir_;
    std::array<std::string, kExtensions.size()> links_;
};

// Texels at most in one file, the harness's memory preflight: 16 Mi texels take about 0.6 GB
// as decoded floats, a float texture and its mips.
constexpr std::uint64_t kMaxTexels = std::uint64_t{1} << 24;

// What loadTextureFile promises about an accepted file (include/sandref/texture/texture_io.h).
void checkTexture(const sandref::Texture& tex, bool mipmaps) {
    using sandref::fuzz::require;
    require(!tex.levels.empty(), "at least one level");
    const sandref::TextureLevel& top = tex.levels.front();
    require(top.width > 0 && top.height > 0, "a non-empty level 0");
    const std::size_t wantLevels =
        mipmaps ? static_cast<std::size_t>(sandref::mipLevelCount(top.width, top.height)) : 1;
    require(tex.levels.size() == wantLevels, "the GL mip chain length");
    for (const sandref::TextureLevel& lv : tex.levels) {
        require(lv.bytes.size() == static_cast<std::size_t>(lv.width) *
                                       static_cast<std::size_t>(lv.height) *
                                       static_cast<std::size_t>(sandref::bytesPerTexel(tex.format)),
                "level bytes = width * height * texel size");
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) {
        return 0;
    }
    static TextureFile file;
    const std::size_t ext = data[0] & 15u;
    const sandref::ColorSpace cs =
        (data[0] & 16u) != 0 ? sandref::ColorSpace::SRGB : sandref::ColorSpace::Linear;
    const bool mipmaps = (data[0] & 32u) != 0;
    const std::string_view bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
    try {
        const std::string& path = file.write(bytes, ext);
        // The renderer's memory preflight judges the size of a texture (passes/memory.h); the
        // harness plays its part with a limit that keeps a run within libFuzzer's 2 GB: a
        // header the loader's own checks allow can still ask for 16384 x 16384 float texels.
        sandref::ImageFileInfo info;
        if (sandref::readTextureFileInfo(path, info).empty() &&
            static_cast<std::uint64_t>(info.width) * static_cast<std::uint64_t>(info.height) >
                kMaxTexels) {
            return 0;
        }
        const sandref::Texture tex = sandref::loadTextureFile(path, cs, mipmaps);
        checkTexture(tex, mipmaps);
    } catch (const sandref::InputError&) {
        // The documented answer to bad input; anything else escaping is a finding.
    } catch (const sandref::RenderError&) {
    }
    return 0;
}

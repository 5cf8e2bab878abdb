// Texture files made byte by byte or through OpenImageIO for the texture loader's tests, and
// the loader's message with stderr watched (test_texture_io.cpp, test_texture_checks.cpp).
#pragma once

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include "sandref/core/error.h"
#include "sandref/texture/texture_io.h"

namespace sandref::test {

namespace fs = std::filesystem;

// A fresh folder under the system temp directory, removed when the test ends.
struct TempDir {
    fs::path path;
    explicit TempDir(const std::string& tag) {
        path = fs::temp_directory_path() /
               ("sandref-texture-test-" + tag + "-" + std::to_string(::getpid()));
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
    std::string file(const std::string& name) const { return (path / name).string(); }
};

// Writes rows top-down exactly as given (file convention), with unassociated alpha.
inline void writeImage(const std::string& path, int w, int h, int nch, OIIO::TypeDesc type,
                       const void* data) {
    auto out = OIIO::ImageOutput::create(path);
    REQUIRE(out);
    OIIO::ImageSpec spec(w, h, nch, type);
    spec.attribute("oiio:UnassociatedAlpha", 1);
    REQUIRE(out->open(path, spec));
    REQUIRE(out->write_image(type, data));
    REQUIRE(out->close());
}

inline bool sameTexture(const Texture& a, const Texture& b) {
    if (a.name != b.name || a.format != b.format || a.colorSpace != b.colorSpace ||
        a.levels.size() != b.levels.size() || a.generator != b.generator ||
        a.generatorParams.size() != b.generatorParams.size()) {
        return false;
    }
    for (std::size_t l = 0; l < a.levels.size(); ++l) {
        if (a.levels[l].width != b.levels[l].width || a.levels[l].height != b.levels[l].height ||
            a.levels[l].bytes != b.levels[l].bytes) {
            return false;
        }
    }
    return a.checksum() == b.checksum();
}

// Everything written to file descriptor 2 while f runs (the test's own view of stderr: a
// library that prints past sandref's capture shows up here).
template <typename F>
std::string stderrDuring(F&& f) {
    std::fflush(stderr);
    std::FILE* tmp = std::tmpfile();
    REQUIRE(tmp != nullptr);
    const int saved = ::dup(2);
    REQUIRE(saved >= 0);
    REQUIRE(::dup2(::fileno(tmp), 2) >= 0);
    try {
        f();
    } catch (...) {
        std::fflush(stderr);
        ::dup2(saved, 2);
        ::close(saved);
        std::fclose(tmp);
        throw;
    }
    std::fflush(stderr);
    ::dup2(saved, 2);
    ::close(saved);
    std::string text;
    std::rewind(tmp);
    char buf[4096];
    std::size_t n = 0;
    while ((n = std::fread(buf, 1, sizeof buf, tmp)) > 0) {
        text.append(buf, n);
    }
    std::fclose(tmp);
    return text;
}

// loadTextureFile's InputError message for path ("" if it loads), and that stderr stayed empty.
inline std::string loadError(const std::string& path) {
    std::string msg = "(loaded)";
    const std::string printed = stderrDuring([&] {
        try {
            (void)loadTextureFile(path, ColorSpace::Linear, false);
        } catch (const InputError& e) {
            msg = e.what();
        }
    });
    INFO(msg);
    CHECK(printed.empty());
    CHECK(msg.find('\n') == std::string::npos); // one line
    return msg;
}

inline std::uint32_t crc32(const std::string& bytes) {
    std::uint32_t c = 0xFFFFFFFFu;
    for (const char ch : bytes) {
        c ^= static_cast<unsigned char>(ch);
        for (int k = 0; k < 8; ++k) {
            c = (c & 1u) != 0 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
        }
    }
    return c ^ 0xFFFFFFFFu;
}

inline std::string be32(std::uint32_t v) {
    return {static_cast<char>(v >> 24), static_cast<char>(v >> 16), static_cast<char>(v >> 8),
            static_cast<char>(v)};
}

inline std::string le32(std::int32_t v) {
    std::string s(4, '\0');
    for (int k = 0; k < 4; ++k) {
        s[static_cast<std::size_t>(k)] =
            static_cast<char>((static_cast<std::uint32_t>(v) >> (8 * k)) & 0xFFu);
    }
    return s;
}

inline std::string pngChunk(const std::string& type, const std::string& data) {
    return be32(static_cast<std::uint32_t>(data.size())) + type + data + be32(crc32(type + data));
}

// An 8-bit RGBA PNG written byte by byte: IHDR, one IDAT of stored (uncompressed) deflate
// blocks, IEND, so that every byte of it is known. `adlerDelta` damages the zlib checksum.
inline std::string makePng(std::uint32_t w, std::uint32_t h, std::uint32_t adlerDelta = 0,
                           std::uint32_t fileW = 0, std::uint32_t fileH = 0) {
    std::string raw;
    for (std::uint32_t y = 0; y < h; ++y) {
        raw += '\0'; // filter type None
        for (std::uint32_t x = 0; x < 4 * w; ++x) {
            raw += static_cast<char>((x * 7 + y * 13) & 0xFF);
        }
    }
    std::string z = "\x78\x01";
    for (std::size_t pos = 0; pos < raw.size() || pos == 0; pos += 65535) {
        const std::size_t n = std::min<std::size_t>(65535, raw.size() - pos);
        const bool last = pos + n >= raw.size();
        z += static_cast<char>(last ? 1 : 0);
        z += static_cast<char>(n & 0xFF);
        z += static_cast<char>(n >> 8);
        z += static_cast<char>(~n & 0xFF);
        z += static_cast<char>((~n >> 8) & 0xFF);
        z += raw.substr(pos, n);
        if (last) {
            break;
        }
    }
    std::uint32_t a = 1, b = 0;
    for (const char ch : raw) {
        a = (a + static_cast<unsigned char>(ch)) % 65521u;
        b = (b + a) % 65521u;
    }
    z += be32(((b << 16) | a) + adlerDelta);
    const std::string ihdr = be32(fileW != 0 ? fileW : w) + be32(fileH != 0 ? fileH : h) +
                             std::string("\x08\x06\x00\x00\x00", 5);
    return std::string("\x89PNG\r\n\x1a\n", 8) + pngChunk("IHDR", ihdr) + pngChunk("IDAT", z) +
           pngChunk("IEND", "");
}

inline void writeBytes(const std::string& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary) << bytes;
}

inline std::string readBytes(const std::string& path) {
    std::ostringstream s;
    s << std::ifstream(path, std::ios::binary).rdbuf();
    return s.str();
}

// The bytes of a 2x2 RGBA float EXR written by OpenImageIO to `file`, and where `key` (an
// attribute's name, type and size as they are laid out) ends in them.
struct SmallExr {
    std::string bytes;
    std::size_t after = 0;
};
inline SmallExr smallExr(const std::string& file, const std::string& key) {
    std::vector<float> px(2 * 2 * 4, 0.5f);
    writeImage(file, 2, 2, 4, OIIO::TypeDesc::FLOAT, px.data());
    SmallExr e{readBytes(file), 0};
    const std::size_t at = e.bytes.find(key);
    REQUIRE(at != std::string::npos);
    e.after = at + key.size();
    return e;
}
} // namespace sandref::test

// The checks of texture files done before and beside the libraries that decode them
// (image_checks.h): the hostile PNG and OpenEXR files that would make libpng, OpenEXR or
// OpenImageIO stall, leak or print on their own, refused with one line naming the file.
#include "image_checks.h"

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iostream>
#include <string_view>
#include <system_error>
#include <utility>

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#include <sanitizer/common_interface_defs.h>
#endif

#include "sandref/core/error.h"
#include "sandref/core/files.h"
#include "sandref/texture/texture_io.h"

namespace sandref::detail {

namespace {

namespace fs = std::filesystem;

constexpr int kMaxTextureSide = 16384;                  // larger files are treated as corrupt input
constexpr std::uint64_t kMaxSamplesPerFileByte = 16384; // checkTextureHeader

std::uint32_t bigEndian32(const unsigned char* p) {
    return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
           std::uint32_t{p[3]};
}

constexpr unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};

// Walks a PNG file's chunk headers up to IEND. A file that ends early never reaches libpng:
// when libpng's read hits the end of the file, OpenImageIO 2.4 longjmps over a std::string (a
// leak the ASan build reports). Everything else (CRCs, the compressed data) is libpng's to
// judge. Returns "" or what is wrong.
std::string checkPngChunks(std::istream& in, std::uintmax_t size) {
    std::uintmax_t pos = sizeof kPngSignature;
    for (;;) {
        unsigned char head[8];
        if (size - pos < 8 || !in.seekg(static_cast<std::streamoff>(pos)) ||
            !in.read(reinterpret_cast<char*>(head), 8)) {
            return "PNG file truncated: it ends before the IEND chunk";
        }
        pos += 8;
        const std::uint32_t length = bigEndian32(head);
        std::string type;
        for (int k = 4; k < 8; ++k) {
            const unsigned char c = head[k];
            if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'))) {
                return "PNG file damaged: invalid chunk type at byte " + std::to_string(pos - 4);
            }
            type += static_cast<char>(c);
        }
        if (length > 0x7FFFFFFFu) {
            return "PNG file damaged: chunk " + type + " has an invalid length";
        }
        const std::uintmax_t rest = std::uintmax_t{length} + 4; // data and CRC
        if (size - pos < rest) {
            return "PNG file truncated: it ends inside chunk " + type + " (" +
                   std::to_string(rest - (size - pos)) + " bytes missing)";
        }
        pos += rest;
        if (type == "IEND") {
            return "";
        }
    }
}

// The texture size limit on a side, for a file's header and an OpenEXR data window alike.
std::string sideProblem(std::int64_t w, std::int64_t h) {
    if (w > kMaxTextureSide || h > kMaxTextureSide) {
        return "size " + std::to_string(w) + "x" + std::to_string(h) + " exceeds " +
               std::to_string(kMaxTextureSide) + " texels on a side";
    }
    return "";
}

std::int32_t littleEndian32(const unsigned char* p) {
    return static_cast<std::int32_t>(std::uint32_t{p[0]} | (std::uint32_t{p[1]} << 8) |
                                     (std::uint32_t{p[2]} << 16) | (std::uint32_t{p[3]} << 24));
}

// What checkExrHeader keeps of one header: the attributes that size OpenEXR's allocations.
struct ExrSizes {
    bool hasWindow = false;
    std::int32_t window[4] = {}; // dataWindow: xMin, yMin, xMax, yMax
    bool hasTiles = false;
    std::uint32_t tile[2] = {}; // tiles: xSize, ySize
    bool hasChunks = false;
    std::int32_t chunks = 0; // chunkCount
    int compression = 0;     // compression (NONE when absent)
};

// Scanlines per chunk of each OpenEXR compression (NONE, RLE, ZIPS, ZIP, PIZ, PXR24, B44,
// B44A, DWAA, DWAB); an unknown one counts as the largest, so the bound stays a lower bound.
int exrLinesPerChunk(int compression) {
    constexpr int kLines[] = {1, 1, 1, 16, 32, 16, 32, 32, 32, 256};
    return compression >= 0 && compression < 10 ? kLines[compression] : 256;
}

// The sizes OpenEXR allocates from, checked against what the file can hold: a data window of
// at most 16384 on a side (the texture limit), non-zero tile sizes, and an offset table (one
// 8-byte entry per chunk of the first level, a lower bound of what any valid file stores) that
// fits in the file. OpenEXR sizes its tables from these values before reading the data, so a
// 400-byte file declaring a reversed window or 1x1 tiles would otherwise stall for seconds.
std::string checkExrSizes(const ExrSizes& e, bool tiled, std::uintmax_t size) {
    if (!e.hasWindow) {
        return "OpenEXR header damaged: no dataWindow (box2i) attribute";
    }
    const std::int64_t w = std::int64_t{e.window[2]} - e.window[0] + 1;
    const std::int64_t h = std::int64_t{e.window[3]} - e.window[1] + 1;
    if (w <= 0 || h <= 0) {
        return "OpenEXR header damaged: dataWindow (" + std::to_string(e.window[0]) + ", " +
               std::to_string(e.window[1]) + ") - (" + std::to_string(e.window[2]) + ", " +
               std::to_string(e.window[3]) + ") is empty";
    }
    if (std::string why = sideProblem(w, h); !why.empty()) {
        return why;
    }
    const auto lines = static_cast<std::uint64_t>(exrLinesPerChunk(e.compression));
    std::uint64_t chunks = (static_cast<std::uint64_t>(h) + lines - 1) / lines;
    if (tiled) {
        if (!e.hasTiles) {
            return "OpenEXR header damaged: a tiled image without a tiles (tiledesc) attribute";
        }
        if (e.tile[0] == 0 || e.tile[1] == 0) {
            return "OpenEXR header damaged: tile size " + std::to_string(e.tile[0]) + "x" +
                   std::to_string(e.tile[1]);
        }
        chunks = ((static_cast<std::uint64_t>(w) + e.tile[0] - 1) / e.tile[0]) *
                 ((static_cast<std::uint64_t>(h) + e.tile[1] - 1) / e.tile[1]);
    }
    if (e.hasChunks) {
        if (e.chunks <= 0) {
            return "OpenEXR header damaged: chunkCount " + std::to_string(e.chunks);
        }
        chunks = std::max(chunks, static_cast<std::uint64_t>(e.chunks));
    }
    if (chunks * 8 > size) {
        return "OpenEXR file truncated: " + std::to_string(chunks) +
               " chunks need an offset table of " + std::to_string(chunks * 8) +
               " bytes, more than the file's " + std::to_string(size);
    }
    return "";
}

// OpenEXR reads a value of a type it knows by its content, not by the declared size: a fixed
// number of bytes, or for a channel list up to its empty name, and then reads the next
// attribute from wherever that left it. A size that disagrees with the content would make it
// read the rest of the header out of step (a channel list's bytes taken as a 1 GB attribute
// size), so the declared size must be exactly what OpenEXR consumes. Types it reads by the
// declared size (string, stringvector, floatvector, idmanifest, unknown types) need only fit
// the file, which the caller checked.
std::string checkExrValue(const std::string& name, const std::string& type,
                          const std::string& value) {
    static constexpr std::pair<std::string_view, std::size_t> kFixed[] = {
        {"box2i", 16},      {"box2f", 16},   {"chromaticities", 32},
        {"compression", 1}, {"double", 8},   {"envmap", 1},
        {"float", 4},       {"int", 4},      {"keycode", 28},
        {"lineOrder", 1},   {"m33f", 36},    {"m33d", 72},
        {"m44f", 64},       {"m44d", 128},   {"rational", 8},
        {"tiledesc", 9},    {"timecode", 8}, {"v2i", 8},
        {"v2f", 8},         {"v2d", 16},     {"v3i", 12},
        {"v3f", 12},        {"v3d", 24},     {"deepImageState", 1}};
    const auto damaged = [&](const std::string& what) {
        return "OpenEXR header damaged: attribute '" + name + "' (" + type + ") " + what;
    };
    for (const auto& [t, bytes] : kFixed) {
        if (type == t) {
            return value.size() == bytes ? std::string()
                                         : damaged("declares " + std::to_string(value.size()) +
                                                   " bytes, not " + std::to_string(bytes));
        }
    }
    if (type == "chlist") {
        // (name\0, int32 type, uint8 pLinear, 3 reserved, int32 xSampling, int32 ySampling)
        // until an empty name.
        std::size_t at = 0;
        for (;;) {
            const std::size_t end = value.find('\0', at);
            if (end == std::string::npos) {
                return damaged("has no end within its " + std::to_string(value.size()) + " bytes");
            }
            if (end == at) {
                ++at;
                break;
            }
            if (end - at > 255) {
                return damaged("has a channel name longer than 255 bytes");
            }
            at = end + 1 + 16;
            if (at > value.size()) {
                return damaged("has no end within its " + std::to_string(value.size()) + " bytes");
            }
        }
        return at == value.size() ? std::string()
                                  : damaged("declares " + std::to_string(value.size()) +
                                            " bytes, its channel list takes " + std::to_string(at));
    }
    if (type == "preview") { // uint32 width, uint32 height, width * height RGBA8 pixels
        if (value.size() < 8) {
            return damaged("declares " + std::to_string(value.size()) + " bytes, less than 8");
        }
        const auto* v = reinterpret_cast<const unsigned char*>(value.data());
        const std::uint64_t w = static_cast<std::uint32_t>(littleEndian32(v));
        const std::uint64_t h = static_cast<std::uint32_t>(littleEndian32(v + 4));
        const std::uint64_t room = (value.size() - 8) / 4; // pixels the value could hold
        if (w != 0 && h > room / w) {                      // w * h > room, without overflow
            return damaged("declares " + std::to_string(value.size()) + " bytes, too few for a " +
                           std::to_string(w) + "x" + std::to_string(h) + " preview");
        }
        const std::uint64_t want = 8 + 4 * w * h;
        return want == value.size()
                   ? std::string()
                   : damaged("declares " + std::to_string(value.size()) + " bytes, a " +
                             std::to_string(w) + "x" + std::to_string(h) + " preview takes " +
                             std::to_string(want));
    }
    return "";
}

// The attributes of an OpenEXR file's headers (one, or each part of a multi-part file), walked
// as the format lays them out: after the magic number and version, (name\0, type\0, int32
// size, size bytes) until an empty name. OpenEXR trusts a declared size and fills a string of
// it before noticing the file ends, which for a hostile 2 GB size stalls for seconds; refuse a
// size past the end of the file first, and a size that is not what OpenEXR will consume
// (checkExrValue). Then checkExrSizes on each header.
std::string checkExrHeader(std::istream& in, std::uintmax_t size, std::uint32_t version) {
    constexpr std::uint32_t kTiled = 0x200, kMultiPart = 0x1000;
    const bool multiPart = (version & kMultiPart) != 0;
    std::uintmax_t pos = 8; // magic number and version field (read by the caller: 4 + 4)
    in.seekg(static_cast<std::streamoff>(pos));
    const auto readName = [&](std::string& name) {
        name.clear();
        for (char c = 0; in.get(c);) {
            ++pos;
            if (c == '\0') {
                return true;
            }
            if (name.size() == 255) {
                return false;
            }
            name += c;
        }
        return false;
    };
    std::string name, type;
    ExrSizes sizes;
    int parts = 0;
    for (int attributes = 0; attributes < 4096; ++attributes) {
        if (!readName(name)) {
            return "OpenEXR header damaged: an attribute name is unterminated or too long";
        }
        if (name.empty()) { // the end of a header
            if (parts > 0 && attributes == 0) {
                return ""; // the empty header that ends a multi-part file's list
            }
            // A part of a multi-part file is tiled when it has a tile description.
            const bool tiled = multiPart ? sizes.hasTiles : (version & kTiled) != 0;
            const std::string why = checkExrSizes(sizes, tiled, size);
            if (!why.empty() || !multiPart) {
                return why;
            }
            sizes = ExrSizes{};
            ++parts;
            attributes = -1;
            continue;
        }
        if (!readName(type)) {
            return "OpenEXR header damaged: attribute '" + name + "' has no type";
        }
        unsigned char b[4] = {};
        if (!in.read(reinterpret_cast<char*>(b), 4)) {
            return "OpenEXR header damaged: attribute '" + name + "' has no size";
        }
        pos += 4;
        const std::int32_t n = littleEndian32(b);
        if (n < 0) {
            return "OpenEXR header damaged: attribute '" + name + "' has a negative size (" +
                   std::to_string(n) + ")";
        }
        if (static_cast<std::uintmax_t>(n) > size - pos) {
            return "OpenEXR header damaged: attribute '" + name + "' declares " +
                   std::to_string(n) + " bytes, past the end of the file";
        }
        std::string value(static_cast<std::size_t>(n), '\0');
        if (!in.read(value.data(), n)) {
            return "OpenEXR header damaged: attribute '" + name + "' cannot be read";
        }
        pos += static_cast<std::uintmax_t>(n);
        const std::string why = checkExrValue(name, type, value);
        if (!why.empty()) {
            return why;
        }
        const auto* v = reinterpret_cast<const unsigned char*>(value.data());
        if (name == "dataWindow" && type == "box2i") {
            sizes.hasWindow = true;
            for (int k = 0; k < 4; ++k) {
                sizes.window[k] = littleEndian32(v + 4 * k);
            }
        } else if (name == "tiles" && type == "tiledesc") {
            sizes.hasTiles = true;
            sizes.tile[0] = static_cast<std::uint32_t>(littleEndian32(v));
            sizes.tile[1] = static_cast<std::uint32_t>(littleEndian32(v + 4));
        } else if (name == "chunkCount" && type == "int") {
            sizes.hasChunks = true;
            sizes.chunks = littleEndian32(v);
        } else if (name == "compression" && type == "compression") {
            sizes.compression = v[0];
        }
    }
    return "OpenEXR header damaged: more than 4096 attributes in one header";
}

// The texture format a file's first bytes announce, or nullptr: PNG, JPEG, OpenEXR, TIFF, BMP
// and Radiance HDR have a signature (TGA has none).
const char* formatOfContent(const unsigned char* b, std::size_t n) {
    const auto starts = [&](std::initializer_list<unsigned char> magic) {
        return n >= magic.size() && std::equal(magic.begin(), magic.end(), b);
    };
    if (starts({0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'})) {
        return "PNG";
    }
    if (starts({0xFF, 0xD8, 0xFF})) {
        return "JPEG";
    }
    if (starts({0x76, 0x2f, 0x31, 0x01})) {
        return "OpenEXR";
    }
    if (starts({'I', 'I', 42, 0}) || starts({'M', 'M', 0, 42})) {
        return "TIFF";
    }
    if (starts({'B', 'M'})) {
        return "BMP";
    }
    if (starts({'#', '?'})) {
        return "Radiance HDR";
    }
    return nullptr;
}

// The format a texture file's extension names (isTextureFileName has accepted it).
std::string formatOfName(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    for (char& c : ext) {
        c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
    }
    static constexpr std::pair<std::string_view, const char*> kNames[] = {
        {".png", "PNG"},     {".jpg", "JPEG"},         {".jpeg", "JPEG"},
        {".exr", "OpenEXR"}, {".tga", "TGA"},          {".tif", "TIFF"},
        {".tiff", "TIFF"},   {".hdr", "Radiance HDR"}, {".bmp", "BMP"}};
    for (const auto& [e, name] : kNames) {
        if (ext == e) {
            return name;
        }
    }
    return "";
}

// Only the reader the extension names is tried (the others are not all meant for hostile
// files), so a file whose signature is another format's would be refused in that reader's
// words ("Not a PNG file"). Say what the file holds instead, and what name reads it.
std::string contentProblem(const std::string& path, const unsigned char* head, std::size_t n) {
    const char* content = formatOfContent(head, n);
    const std::string named = formatOfName(path);
    if (content == nullptr || named.empty() || named == content) {
        return "";
    }
    static constexpr std::pair<std::string_view, std::string_view> kExtension[] = {
        {"PNG", ".png"},  {"JPEG", ".jpg"}, {"OpenEXR", ".exr"},
        {"TIFF", ".tif"}, {"BMP", ".bmp"},  {"Radiance HDR", ".hdr"}};
    std::string ext;
    for (const auto& [name, e] : kExtension) {
        ext = name == content ? std::string(e) : ext;
    }
    return "the file holds " + std::string(content) + " data, not " + named + " as its name '" +
           fs::path(path).extension().string() + "' says (name it " + ext + " to read it)";
}

} // namespace

[[noreturn]] void failTextureFile(const std::string& path, const std::string& why) {
    throw InputError(path + ": cannot read texture: " + (why.empty() ? "unknown error" : why));
}

std::string libraryMessage(const std::string& reported, const std::string& printed) {
    std::string out;
    const auto lines = [](const std::string& text, auto&& f) {
        std::size_t pos = 0;
        while (pos < text.size()) {
            std::size_t end = text.find_first_of("\r\n", pos);
            if (end == std::string::npos) {
                end = text.size();
            }
            std::string line = text.substr(pos, end - pos);
            pos = end + 1;
            while (!line.empty() && line.back() == ' ') {
                line.pop_back();
            }
            if (!line.empty()) {
                f(line);
            }
        }
    };
    const auto add = [&](const std::string& line) {
        if (out.find(line) != std::string::npos || out.size() > 1000) {
            return;
        }
        out += (out.empty() ? "" : "; ") + line;
    };
    lines(reported, add);
    lines(printed, [&](const std::string& line) {
        std::string core = line;
        for (const char* prefix : {"libpng error: ", "libpng warning: "}) {
            if (core.rfind(prefix, 0) == 0) {
                core = core.substr(std::strlen(prefix));
            }
        }
        if (out.find(core) == std::string::npos) {
            add(line);
        }
    });
    for (char& c : out) {
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7F) {
            c = '?';
        }
    }
    return out;
}

StderrCapture::StderrCapture() : lock_(mutex()) {
    std::fflush(stderr);
    std::cerr.flush();
    std::clog.flush();
    sink_ = ::memfd_create("sandref-stderr", MFD_CLOEXEC);
    if (sink_ < 0) {
        sink_ = ::open("/dev/null", O_WRONLY | O_CLOEXEC); // silence without the text
    }
    if (sink_ < 0) {
        return;
    }
    saved_ = ::fcntl(2, F_DUPFD_CLOEXEC, 3);
    if (saved_ < 0 || ::dup2(sink_, 2) < 0) {
        if (saved_ >= 0) {
            ::close(saved_);
        }
        ::close(sink_);
        saved_ = sink_ = -1;
        return;
    }
    setSanitizerReportFd(saved_);
}

std::string StderrCapture::finish() {
    std::string text;
    if (saved_ < 0) {
        return text;
    }
    std::fflush(stderr);
    std::cerr.flush();
    ::dup2(saved_, 2);
    ::close(saved_);
    saved_ = -1;
    setSanitizerReportFd(2);
    if (::lseek(sink_, 0, SEEK_SET) == 0) {
        char buf[4096];
        ssize_t n = 0;
        while (text.size() < 65536 && (n = ::read(sink_, buf, sizeof buf)) > 0) {
            text.append(buf, static_cast<std::size_t>(n));
        }
    }
    ::close(sink_);
    sink_ = -1;
    return text;
}

std::mutex& StderrCapture::mutex() {
    static std::mutex m;
    return m;
}
void StderrCapture::setSanitizerReportFd(int fd) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
    __sanitizer_set_report_fd(reinterpret_cast<void*>(static_cast<std::intptr_t>(fd)));
#else
    (void)fd;
#endif
}
std::uintmax_t checkTextureFile(const std::string& path) {
    const std::string problem = fileProblem(path, /*regularOnly=*/true);
    if (!problem.empty()) {
        failTextureFile(path, problem);
    }
    if (!isTextureFileName(path)) {
        failTextureFile(path, "unsupported format '" + fs::path(path).extension().string() + "' (" +
                                  std::string(kTextureFormats) + ")");
    }
    std::error_code ec;
    const std::uintmax_t size = fs::file_size(path, ec);
    if (ec) {
        failTextureFile(path, ec.message());
    }
    if (size == 0) {
        failTextureFile(path, "empty file (0 bytes)");
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        const int e = errno;
        failTextureFile(path,
                        e != 0 ? std::generic_category().message(e) : std::string("cannot open"));
    }
    unsigned char sig[sizeof kPngSignature] = {};
    const std::size_t head = static_cast<std::size_t>(std::min<std::uintmax_t>(size, sizeof sig));
    const bool read = static_cast<bool>(
        in.read(reinterpret_cast<char*>(sig), static_cast<std::streamsize>(head)));
    if (std::string why = contentProblem(path, sig, read ? head : 0); !why.empty()) {
        failTextureFile(path, why);
    }
    if (size >= sizeof kPngSignature && read && std::memcmp(sig, kPngSignature, sizeof sig) == 0) {
        const std::string why = checkPngChunks(in, size);
        if (!why.empty()) {
            failTextureFile(path, why);
        }
    }
    static constexpr unsigned char kExrMagic[4] = {0x76, 0x2f, 0x31, 0x01};
    if (size >= 8 && std::memcmp(sig, kExrMagic, sizeof kExrMagic) == 0) {
        in.clear();
        const auto version = static_cast<std::uint32_t>(littleEndian32(sig + 4));
        const std::string why = checkExrHeader(in, size, version);
        if (!why.empty()) {
            failTextureFile(path, why);
        }
    }
    return size;
}

std::string checkTextureHeader(const ImageFileInfo& info, std::uintmax_t fileBytes) {
    if (info.width <= 0 || info.height <= 0 || info.channels <= 0) {
        return "empty image (" + std::to_string(info.width) + "x" + std::to_string(info.height) +
               ", " + std::to_string(info.channels) + " channels)";
    }
    if (info.depth > 1) {
        return "volume images are not supported (depth " + std::to_string(info.depth) + ")";
    }
    if (std::string why = sideProblem(info.width, info.height); !why.empty()) {
        return why;
    }
    const std::uint64_t samples = static_cast<std::uint64_t>(info.width) *
                                  static_cast<std::uint64_t>(info.height) *
                                  static_cast<std::uint64_t>(info.channels);
    // A decoder does work for every declared sample, whatever the file holds: a 200-byte TIFF
    // declaring 15108x8196 kept OpenImageIO busy for seconds filling it in. No lossless coding
    // of these formats packs more than about 8 300 samples into a byte (zlib's 1032:1 on 1-bit
    // samples, eight to a byte), so twice that is refused as a damaged or hostile header.
    if (samples > kMaxSamplesPerFileByte * static_cast<std::uint64_t>(fileBytes)) {
        return "size " + std::to_string(info.width) + "x" + std::to_string(info.height) + " with " +
               std::to_string(info.channels) + " channels is " + std::to_string(samples) +
               " samples, more than a file of " + std::to_string(fileBytes) +
               " bytes can hold (at most " + std::to_string(kMaxSamplesPerFileByte) +
               " samples per byte)";
    }
    return "";
}
} // namespace sandref::detail

// Texture files through OpenImageIO: loading with the v = 0 at the bottom convention, and the
// export of every mip level plus a JSON manifest (read back exactly by importTextures).
#include "sandref/texture/texture_io.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <set>
#include <string_view>
#include <system_error>

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <nlohmann/json.hpp>
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#include <sanitizer/common_interface_defs.h>
#endif

#include "sandref/core/error.h"
#include "sandref/core/files.h"
#include "sandref/core/output_files.h"
#include "sandref/image/image_files.h"
#include "sandref/image/image_read.h"

namespace sandref {

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

constexpr int kMaxTextureSide = 16384; // larger files are treated as corrupt input
// width * height * channels (as stored in the file) at most: 2^28 samples, e.g. 8192 x 8192
// RGBA or 16384 x 16384 grey; refused before any pixel buffer is allocated.
constexpr std::uint64_t kMaxTextureSamples = std::uint64_t{1} << 28;
constexpr std::uint64_t kMaxSamplesPerFileByte = 16384; // checkHeader

[[noreturn]] void fail(const std::string& path, const std::string& why) {
    throw InputError(path + ": cannot read texture: " + (why.empty() ? "unknown error" : why));
}

// What the libraries said, as one line: OpenImageIO's message lines, then any line a library
// printed to stderr that does not repeat them (libpng prints "libpng error: X" itself, and
// OpenImageIO reports "PNG read error: X" as well), joined with "; ", control characters
// replaced, at most about 1000 characters.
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

// Redirects file descriptor 2 into an anonymous memory file while a library decodes an image,
// so that messages a library prints itself (libpng's default error handler writes to stderr
// even when OpenImageIO reports the same error) end up in sandref's one error line instead.
// Captures are serialised by a mutex; output of other threads during the short window would
// be captured too (textures are loaded one at a time, before rendering starts). Sanitizer
// reports keep going to the real stderr. If any step fails, nothing is redirected.
class StderrCapture {
public:
    StderrCapture() : lock_(mutex()) {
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
    StderrCapture(const StderrCapture&) = delete;
    StderrCapture& operator=(const StderrCapture&) = delete;
    ~StderrCapture() { (void)finish(); }

    // Restores stderr and returns what was written to it (at most 64 KiB).
    std::string finish() {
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

private:
    static std::mutex& mutex() {
        static std::mutex m;
        return m;
    }
    static void setSanitizerReportFd(int fd) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
        __sanitizer_set_report_fd(reinterpret_cast<void*>(static_cast<std::intptr_t>(fd)));
#else
        (void)fd;
#endif
    }
    std::unique_lock<std::mutex> lock_;
    int saved_ = -1, sink_ = -1;
};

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

// Checks done before any library sees the file: it exists, is a non-empty regular file with a
// supported extension, a PNG (by its signature, whatever the name) is complete up to its IEND
// chunk, and an OpenEXR header declares no attribute larger than the file and sizes that fit
// it (checkExrSizes).
std::uintmax_t checkFile(const std::string& path) {
    const std::string problem = fileProblem(path, /*regularOnly=*/true);
    if (!problem.empty()) {
        fail(path, problem);
    }
    if (!isTextureFileName(path)) {
        fail(path, "unsupported format '" + fs::path(path).extension().string() + "' (" +
                       std::string(kTextureFormats) + ")");
    }
    std::error_code ec;
    const std::uintmax_t size = fs::file_size(path, ec);
    if (ec) {
        fail(path, ec.message());
    }
    if (size == 0) {
        fail(path, "empty file (0 bytes)");
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        const int e = errno;
        fail(path, e != 0 ? std::generic_category().message(e) : std::string("cannot open"));
    }
    unsigned char sig[sizeof kPngSignature] = {};
    if (size >= sizeof kPngSignature && in.read(reinterpret_cast<char*>(sig), sizeof sig) &&
        std::memcmp(sig, kPngSignature, sizeof sig) == 0) {
        const std::string why = checkPngChunks(in, size);
        if (!why.empty()) {
            fail(path, why);
        }
    }
    static constexpr unsigned char kExrMagic[4] = {0x76, 0x2f, 0x31, 0x01};
    if (size >= 8 && std::memcmp(sig, kExrMagic, sizeof kExrMagic) == 0) {
        in.clear();
        const auto version = static_cast<std::uint32_t>(littleEndian32(sig + 4));
        const std::string why = checkExrHeader(in, size, version);
        if (!why.empty()) {
            fail(path, why);
        }
    }
    return size;
}

// The OpenImageIO reader's size checks, run on the header before any pixel is decoded.
std::string checkHeader(const ImageFileInfo& info, std::uintmax_t fileBytes) {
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
    if (samples > kMaxTextureSamples) {
        return "size " + std::to_string(info.width) + "x" + std::to_string(info.height) + " with " +
               std::to_string(info.channels) + " channels is " + std::to_string(samples) +
               " samples, more than the limit of " + std::to_string(kMaxTextureSamples) +
               " (8192x8192 RGBA)";
    }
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

// Reads channels [0, min(nch, maxChannels)) as `want` (UInt8 / UInt16 / Float), or, for
// Other, as UInt8 for 8-bit files and Float otherwise. Throws InputError with what the libraries
// said; nothing they print reaches stderr.
DecodedImage readImage(const std::string& path, SampleType want, int maxChannels) {
    const std::uintmax_t fileBytes = checkFile(path);
    DecodedImage img;
    ImageReadOptions opt;
    opt.type = want;
    opt.maxChannels = maxChannels;
    opt.unassociatedAlpha = true; // keep PNG bytes exactly as stored
    std::string why, printed;
    {
        StderrCapture capture;
        why = decodeImageFile(path, opt, img, [fileBytes](const ImageFileInfo& info) {
            return checkHeader(info, fileBytes);
        });
        printed = capture.finish();
    }
    if (!why.empty()) {
        fail(path, libraryMessage(why, printed));
    }
    return img;
}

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
                    if (!std::isfinite(px[c])) {
                        fail(path, std::string("non-finite value ") +
                                       (std::isnan(px[c]) ? "nan"
                                        : px[c] > 0       ? "inf"
                                                          : "-inf") +
                                       " in channel " + std::to_string(map[c]) + " of texel (" +
                                       std::to_string(i) + ", " + std::to_string(fileRow) +
                                       ") (column, row from the top of the file)");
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
                    fail(file, "size or channel count differs from the manifest");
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

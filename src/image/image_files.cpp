// EXR (OpenEXR) and PNG (libpng) writers over a CheckedFile.
#include "sandref/image/image_files.h"

#include <algorithm>
#include <cerrno>
#include <csetjmp>
#include <cstddef>
#include <exception>
#include <system_error>
#include <vector>

#include <OpenEXR/IexBaseExc.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFloatAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfMatrixAttribute.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfThreading.h>
#include <OpenEXR/ImfTiledOutputFile.h>
#include <png.h>

#include "checked_file.h"
#include "sandref/core/error.h"

namespace sandref {

namespace {

const std::string& softwareName() {
    static const std::string name = std::string("sandref ") + SANDREF_VERSION;
    return name;
}

std::string oneLine(std::string s) {
    for (char& c : s) {
        if (c == '\n' || c == '\r') {
            c = ' ';
        }
    }
    while (!s.empty() && s.back() == ' ') {
        s.pop_back();
    }
    return s;
}

// Throws "<display>: cannot write <what>: <reason>", the system's reason first (a full disk
// also makes the encoder fail, with a vaguer message).
[[noreturn]] void fail(const std::string& display, const char* what, int err,
                       const std::string& encoderMsg) {
    const std::string why = err != 0 ? std::error_code(err, std::generic_category()).message()
                            : encoderMsg.empty() ? std::string("the encoder failed")
                                                 : oneLine(encoderMsg);
    throw RenderError(display + ": cannot write " + what + ": " + why);
}

// OpenEXR's output stream over a CheckedFile.
class ExrStream final : public Imf::OStream {
public:
    ExrStream(const std::string& path, detail::CheckedFile& f)
        : Imf::OStream(path.c_str()), mFile(f) {}
    void write(const char c[], int n) override {
        if (n < 0 || !mFile.pwrite(c, static_cast<std::size_t>(n), mPos)) {
            throw Iex::IoExc("write failed");
        }
        mPos += static_cast<std::uint64_t>(n);
    }
    std::uint64_t tellp() override { return mPos; }
    void seekp(std::uint64_t pos) override { mPos = pos; }

private:
    detail::CheckedFile& mFile;
    std::uint64_t mPos = 0;
};

Imf::Compression imfCompression(ExrCompression c) {
    switch (c) {
    case ExrCompression::Zip: return Imf::ZIP_COMPRESSION;
    case ExrCompression::Zips: return Imf::ZIPS_COMPRESSION;
    case ExrCompression::Piz: return Imf::PIZ_COMPRESSION;
    case ExrCompression::None: return Imf::NO_COMPRESSION;
    case ExrCompression::Rle: return Imf::RLE_COMPRESSION;
    }
    return Imf::ZIP_COMPRESSION;
}

void insertAttribute(Imf::Header& h, const ExrAttribute& a) {
    if (const auto* s = std::get_if<std::string>(&a.value)) {
        h.insert(a.name, Imf::StringAttribute(*s));
    } else if (const auto* f = std::get_if<float>(&a.value)) {
        h.insert(a.name, Imf::FloatAttribute(*f));
    } else if (const auto* m = std::get_if<ExrMatrix>(&a.value)) {
        float rows[4][4];
        for (int r = 0; r < 4; ++r) {
            for (int c = 0; c < 4; ++c) {
                rows[r][c] = (*m)[static_cast<std::size_t>(4 * r + c)];
            }
        }
        h.insert(a.name, Imf::M44fAttribute(Imath::M44f(rows)));
    }
}

// libpng reports errors through a callback that must not return: it records the message and
// jumps back to writePngRows.
struct PngState {
    detail::CheckedFile* file = nullptr; // the file written, or
    std::string* memory = nullptr;       // the string appended to
    std::uint64_t pos = 0;
    char message[256] = {};
};

void pngWrite(png_structp png, png_bytep data, png_size_t n) {
    auto* s = static_cast<PngState*>(png_get_io_ptr(png));
    if (s->memory != nullptr) {
        s->memory->append(reinterpret_cast<const char*>(data), n);
    } else if (!s->file->pwrite(data, n, s->pos)) {
        png_error(png, "write failed");
    }
    s->pos += n;
}

void pngFlush(png_structp) {}

void pngError(png_structp png, png_const_charp msg) {
    auto* s = static_cast<PngState*>(png_get_error_ptr(png));
    std::snprintf(s->message, sizeof s->message, "%s", msg != nullptr ? msg : "libpng error");
    std::longjmp(png_jmpbuf(png), 1);
}

void pngWarning(png_structp, png_const_charp) {}

// The libpng calls, with nothing but trivially destructible locals, since an error longjmps out
// of them. Returns false on an error (state.message says which).
bool writePngRows(PngState& state, const PngImage& img, png_bytep* rows, png_text* text,
                  int ntext) {
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &state, pngError, pngWarning);
    if (png == nullptr) {
        std::snprintf(state.message, sizeof state.message, "out of memory");
        return false;
    }
    png_infop info = png_create_info_struct(png);
    if (info == nullptr || setjmp(png_jmpbuf(png)) != 0) {
        png_destroy_write_struct(&png, info != nullptr ? &info : nullptr);
        if (state.message[0] == '\0') {
            std::snprintf(state.message, sizeof state.message, "out of memory");
        }
        return false;
    }
    png_set_write_fn(png, &state, pngWrite, pngFlush);
    static constexpr int kColorType[4] = {PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA,
                                          PNG_COLOR_TYPE_RGB, PNG_COLOR_TYPE_RGB_ALPHA};
    png_set_IHDR(png, info, static_cast<png_uint_32>(img.width),
                 static_cast<png_uint_32>(img.height), img.bitDepth, kColorType[img.channels - 1],
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    if (img.srgb) {
        png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
    } else if (img.linear) {
        png_set_gAMA_fixed(png, info, PNG_FP_1); // file gamma 1.0: the samples are linear
    }
    png_set_text(png, info, text, ntext);
    // zlib level 3 (PngImage::zlibLevel by default) with the Sub and Up filters only: a 1080p
    // frame in a fraction of the default settings' time, a few percent larger (docs/performance.md,
    // "Start-up and output"). Without rowFilters no row is filtered (the HTML report's images,
    // docs/compare.md).
    png_set_compression_level(png, img.zlibLevel);
    png_set_filter(png, PNG_FILTER_TYPE_BASE,
                   img.rowFilters ? PNG_FILTER_SUB | PNG_FILTER_UP : PNG_FILTER_NONE);
    png_write_info(png, info);
    if (img.bitDepth == 16) {
        png_set_swap(png); // native little-endian samples; PNG stores big-endian
    }
    png_write_image(png, rows);
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    return true;
}

} // namespace

// Runs `encode` on an EXR stream into `file` (a temporary of an OutputSet): an exception of the
// encoder and a failed write or close are one error naming `display`.
template <typename Encode>
void encodeExr(const std::string& file, const std::string& display, Encode&& encode) {
    detail::CheckedFile out(file);
    std::string encoderMsg;
    if (out.error() == 0) {
        try {
            ExrStream stream(file, out);
            encode(stream);
        } catch (const std::exception& e) {
            encoderMsg = e.what();
            if (encoderMsg.empty()) {
                encoderMsg = "the encoder failed";
            }
        }
    }
    const int err = out.closeFile();
    if (err != 0 || !encoderMsg.empty()) {
        fail(display, "EXR", err, encoderMsg);
    }
}

void writeExrFile(const std::string& file, const std::string& display, int width, int height,
                  std::span<const ExrChannel> channels, std::span<const ExrAttribute> attributes,
                  int threads, ExrCompression compression, const Rect& dataWindow) {
    if (channels.empty()) {
        throw RenderError(display + ": no channels to write");
    }
    const Rect dw = dataWindow.empty() ? Rect{0, 0, width, height} : dataWindow;
    if (dw.x0 < 0 || dw.y0 < 0 || dw.x1 > width || dw.y1 > height) {
        throw RenderError(display + ": the data window lies outside the image");
    }
    Imf::Header header(Imath::Box2i(Imath::V2i(0, 0), Imath::V2i(width - 1, height - 1)),
                       Imath::Box2i(Imath::V2i(dw.x0, dw.y0), Imath::V2i(dw.x1 - 1, dw.y1 - 1)));
    header.compression() = imfCompression(compression);
    header.zipCompressionLevel() = kExrZipLevel;
    header.insert("Software", Imf::StringAttribute(softwareName()));
    for (const ExrAttribute& a : attributes) {
        insertAttribute(header, a);
    }
    Imf::FrameBuffer fb;
    for (const ExrChannel& c : channels) {
        header.channels().insert(c.name, Imf::Channel(Imf::FLOAT));
        const std::size_t xs = sizeof(float) * static_cast<std::size_t>(c.stride);
        // OpenEXR only reads through the slice when writing.
        fb.insert(c.name,
                  Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(const_cast<float*>(c.plane)), xs,
                             xs * static_cast<std::size_t>(width)));
    }
    // OpenEXR compresses blocks of scanlines in parallel on its own thread pool.
    const int want = std::max(1, threads);
    if (Imf::globalThreadCount() != want) {
        Imf::setGlobalThreadCount(want);
    }
    encodeExr(file, display, [&](ExrStream& stream) {
        Imf::OutputFile exr(stream, header, want);
        exr.setFrameBuffer(fb);
        exr.writePixels(dw.height());
    });
}

void writeMipmappedExrFile(const std::string& file, const std::string& display,
                           std::span<const ExrMipLevel> levels,
                           std::span<const ExrAttribute> attributes) {
    if (levels.empty() || levels[0].width <= 0 || levels[0].height <= 0) {
        throw RenderError(display + ": no level to write");
    }
    const int w = levels[0].width, h = levels[0].height;
    const bool mips = levels.size() > 1;
    int count = 1; // ROUND_DOWN: floor(log2(max(w, h))) + 1 levels
    while ((std::max(w, h) >> count) > 0) {
        ++count;
    }
    if (mips && levels.size() != static_cast<std::size_t>(count)) {
        throw RenderError(display + ": " + std::to_string(levels.size()) +
                          " mip levels, but OpenEXR's chain of " + std::to_string(w) + "x" +
                          std::to_string(h) + " has " + std::to_string(count));
    }
    for (std::size_t l = 0; l < levels.size(); ++l) {
        const int lw = std::max(1, w >> l), lh = std::max(1, h >> l);
        if (levels[l].width != lw || levels[l].height != lh || levels[l].rgba == nullptr) {
            throw RenderError(display + ": level " + std::to_string(l) + " is " +
                              std::to_string(levels[l].width) + "x" +
                              std::to_string(levels[l].height) + ", OpenEXR's rule gives " +
                              std::to_string(lw) + "x" + std::to_string(lh));
        }
    }
    Imf::Header header(w, h);
    header.compression() = Imf::ZIP_COMPRESSION;
    header.setTileDescription(
        Imf::TileDescription(64, 64, mips ? Imf::MIPMAP_LEVELS : Imf::ONE_LEVEL, Imf::ROUND_DOWN));
    header.insert("Software", Imf::StringAttribute(softwareName()));
    for (const ExrAttribute& a : attributes) {
        insertAttribute(header, a);
    }
    static constexpr const char* kNames[4] = {"R", "G", "B", "A"};
    for (const char* n : kNames) {
        header.channels().insert(n, Imf::Channel(Imf::FLOAT));
    }
    encodeExr(file, display, [&](ExrStream& stream) {
        Imf::TiledOutputFile exr(stream, header, 1);
        for (int l = 0; l < exr.numLevels(); ++l) {
            const ExrMipLevel& lv = levels[static_cast<std::size_t>(l)];
            Imf::FrameBuffer fb;
            const std::size_t xs = 4 * sizeof(float);
            for (int c = 0; c < 4; ++c) {
                fb.insert(kNames[c],
                          Imf::Slice(Imf::FLOAT,
                                     reinterpret_cast<char*>(const_cast<float*>(lv.rgba + c)), xs,
                                     xs * static_cast<std::size_t>(lv.width)));
            }
            exr.setFrameBuffer(fb);
            exr.writeTiles(0, exr.numXTiles(l) - 1, 0, exr.numYTiles(l) - 1, l);
        }
    });
}

namespace {

// The row pointers and text chunks of `image` for writePngRows; throws on an invalid image.
struct PngParts {
    std::vector<png_bytep> rows;
    std::vector<PngText> all;
    std::vector<png_text> text;
    PngParts(const std::string& display, const PngImage& image) {
        if (image.width <= 0 || image.height <= 0 || image.channels < 1 || image.channels > 4 ||
            (image.bitDepth != 8 && image.bitDepth != 16) || image.pixels == nullptr) {
            throw RenderError(display + ": cannot write " + image.what + ": invalid image");
        }
        const std::size_t rowBytes = static_cast<std::size_t>(image.width) *
                                     static_cast<std::size_t>(image.channels) *
                                     static_cast<std::size_t>(image.bitDepth / 8);
        rows.resize(static_cast<std::size_t>(image.height));
        for (std::size_t y = 0; y < rows.size(); ++y) {
            rows[y] =
                const_cast<png_bytep>(static_cast<const png_byte*>(image.pixels) + y * rowBytes);
        }
        all = {{"Software", softwareName()}};
        all.insert(all.end(), image.text.begin(), image.text.end());
        text.resize(all.size());
        for (std::size_t i = 0; i < all.size(); ++i) {
            text[i].compression = PNG_TEXT_COMPRESSION_NONE;
            text[i].key = const_cast<char*>(all[i].key.c_str());
            text[i].text = const_cast<char*>(all[i].value.c_str());
            text[i].text_length = all[i].value.size();
        }
    }
};

} // namespace

void writePngFile(const std::string& file, const std::string& display, const PngImage& image) {
    PngParts parts(display, image);
    detail::CheckedFile out(file);
    PngState state;
    state.file = &out;
    bool ok = out.error() == 0 && writePngRows(state, image, parts.rows.data(), parts.text.data(),
                                               static_cast<int>(parts.text.size()));
    const int err = out.closeFile();
    if (err != 0 || !ok) {
        fail(display, image.what, err, state.message);
    }
}

std::string encodePng(const std::string& display, const PngImage& image) {
    PngParts parts(display, image);
    std::string bytes;
    PngState state;
    state.memory = &bytes;
    if (!writePngRows(state, image, parts.rows.data(), parts.text.data(),
                      static_cast<int>(parts.text.size()))) {
        throw RenderError(display + ": cannot encode " + image.what + ": " + state.message);
    }
    return bytes;
}

void writePngFile(const std::string& file, const std::string& display, int width, int height,
                  const std::uint8_t* rgb) {
    PngImage img;
    img.width = width;
    img.height = height;
    img.pixels = rgb;
    writePngFile(file, display, img);
}

} // namespace sandref

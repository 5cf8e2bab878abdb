// EXR string attributes and PNG colour chunks, header only (image_tags.h).
#include "sandref/image/image_tags.h"

#include <array>
#include <csetjmp>
#include <cstdio>
#include <exception>
#include <fstream>
#include <memory>

#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <png.h>

namespace sandref {

namespace {

struct PngRead {
    char message[256] = "";
};

void pngError(png_structp png, png_const_charp msg) {
    auto* s = static_cast<PngRead*>(png_get_error_ptr(png));
    std::snprintf(s->message, sizeof s->message, "%s", msg != nullptr ? msg : "libpng error");
    std::longjmp(png_jmpbuf(png), 1);
}

void pngWarning(png_structp, png_const_charp) {}

// The libpng calls, with nothing but trivially destructible locals, since an error longjmps out.
bool readPngChunks(std::FILE* f, PngRead& state, ImageTags& out) {
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &state, pngError, pngWarning);
    if (png == nullptr) {
        return false;
    }
    png_infop info = png_create_info_struct(png);
    if (info == nullptr || setjmp(png_jmpbuf(png)) != 0) {
        png_destroy_read_struct(&png, info != nullptr ? &info : nullptr, nullptr);
        return false;
    }
    png_init_io(png, f);
    png_read_info(png, info); // every chunk before the image data: where colour chunks must be
    int intent = 0;
    out.pngSrgb = png_get_sRGB(png, info, &intent) != 0;
    double gamma = 0.0;
    if (png_get_gAMA(png, info, &gamma) != 0) {
        out.pngGamma = gamma;
    }
    png_charp name = nullptr;
    int compression = 0;
    png_bytep profile = nullptr;
    png_uint_32 length = 0;
    if (png_get_iCCP(png, info, &name, &compression, &profile, &length) != 0) {
        out.pngIccName = name != nullptr ? name : "";
    }
    png_destroy_read_struct(&png, &info, nullptr);
    return true;
}

} // namespace

std::string readImageTags(const std::string& path, ImageTags& out) {
    out = ImageTags{};
    std::array<unsigned char, 8> sig{};
    {
        std::ifstream in(path, std::ios::binary);
        in.read(reinterpret_cast<char*>(sig.data()), sig.size());
        if (in.gcount() < 4) {
            return "";
        }
    }
    if (sig[0] == 0x76 && sig[1] == 0x2f && sig[2] == 0x31 && sig[3] == 0x01) {
        out.container = ImageContainer::Exr;
        try {
            Imf::InputFile file(path.c_str());
            const Imf::Header& h = file.header();
            for (auto it = h.begin(); it != h.end(); ++it) {
                if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute())) {
                    out.exrStrings[it.name()] = s->value();
                }
            }
        } catch (const std::exception& e) {
            return e.what();
        }
        return "";
    }
    if (sig[0] == 0xff && sig[1] == 0xd8 && sig[2] == 0xff) {
        out.container = ImageContainer::Jpeg;
        return "";
    }
    if (png_sig_cmp(sig.data(), 0, sig.size()) != 0) {
        return "";
    }
    out.container = ImageContainer::Png;
    const std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"),
                                                            &std::fclose);
    if (!f) {
        return "cannot open";
    }
    PngRead state;
    if (!readPngChunks(f.get(), state, out)) {
        return state.message[0] != '\0' ? state.message : "cannot read the PNG header";
    }
    return "";
}

} // namespace sandref

// libsandref_image_oiio.so: sandref's image reader over OpenImageIO (image_read.h). Nothing
// here throws across the plugin boundary: every failure is a returned message.
#include <algorithm>
#include <new>

#include <OpenImageIO/imageio.h>

#include "sandref/image/image_read.h"

namespace sandref {

namespace {

ImageFileInfo describe(OIIO::ImageInput& in) {
    const OIIO::ImageSpec& s = in.spec();
    ImageFileInfo info;
    info.width = s.width;
    info.height = s.height;
    // The display window's origin is the frame's: the data window's position relative to it.
    info.x = s.x - s.full_x;
    info.y = s.y - s.full_y;
    info.fullWidth = s.full_width;
    info.fullHeight = s.full_height;
    info.depth = s.depth;
    info.channels = s.nchannels;
    info.channelNames = s.channelnames;
    switch (s.format.basetype) {
    case OIIO::TypeDesc::UINT8: info.stored = SampleType::UInt8; break;
    case OIIO::TypeDesc::UINT16: info.stored = SampleType::UInt16; break;
    case OIIO::TypeDesc::HALF: info.stored = SampleType::Half; break;
    case OIIO::TypeDesc::FLOAT: info.stored = SampleType::Float; break;
    default: info.stored = SampleType::Other; break;
    }
    info.floating = s.format.is_floating_point();
    return info;
}

OIIO::TypeDesc oiioType(SampleType t) {
    switch (t) {
    case SampleType::UInt8: return OIIO::TypeDesc::UINT8;
    case SampleType::UInt16: return OIIO::TypeDesc::UINT16;
    default: return OIIO::TypeDesc::FLOAT;
    }
}

std::string info(const std::string& path, bool onlyNamedReader, ImageFileInfo& out) {
    (void)OIIO::geterror();
    OIIO::attribute("try_all_readers", onlyNamedReader ? 0 : 1);
    auto in = OIIO::ImageInput::open(path);
    if (!in) {
        const std::string why = OIIO::geterror();
        return why.empty() ? "not an image file OpenImageIO can read" : why;
    }
    out = describe(*in);
    out.multiPart = in->seek_subimage(1, 0);
    in->close();
    (void)in->geterror();
    return "";
}

std::string decodeImpl(const std::string& path, const ImageReadOptions& opt, DecodedImage& out,
                       const std::function<std::string(const ImageFileInfo&)>& check) {
    (void)OIIO::geterror(); // a stale message from elsewhere must not become this file's
    OIIO::attribute("try_all_readers", opt.onlyNamedReader ? 0 : 1);
    OIIO::ImageSpec config;
    if (opt.unassociatedAlpha) {
        config.attribute("oiio:UnassociatedAlpha", 1);
    }
    auto in = OIIO::ImageInput::open(path, &config);
    if (!in) {
        const std::string why = OIIO::geterror();
        return why.empty() ? "not an image file OpenImageIO can read" : why;
    }
    const auto done = [&](std::string why) {
        const std::string pending = in->geterror();
        in->close();
        (void)in->geterror();
        return why.empty() ? pending : why;
    };
    out.info = describe(*in);
    out.info.multiPart = in->seek_subimage(1, 0);
    in->seek_subimage(0, 0);
    if (check) {
        if (std::string why = check(out.info); !why.empty()) {
            return done(why);
        }
    }
    const OIIO::ImageSpec& spec = in->spec();
    out.channels = std::min(spec.nchannels, opt.maxChannels);
    SampleType want = opt.type;
    if (want == SampleType::Other) {
        want = spec.format == OIIO::TypeDesc::UINT8 ? SampleType::UInt8 : SampleType::Float;
    }
    out.type = want;
    const OIIO::TypeDesc t = oiioType(want);
    out.data.resize(static_cast<std::size_t>(spec.width) * static_cast<std::size_t>(spec.height) *
                    static_cast<std::size_t>(out.channels) * t.size());
    // read_image can succeed with errors pending (a truncated TIFF strip): those count too.
    if (!in->read_image(0, 0, 0, out.channels, t, out.data.data()) || in->has_error()) {
        const std::string why = in->geterror();
        return done(why.empty() ? "cannot decode the image data" : why);
    }
    return done("");
}

std::string decode(const std::string& path, const ImageReadOptions& opt, DecodedImage& out,
                   const std::function<std::string(const ImageFileInfo&)>& check) {
    try {
        return decodeImpl(path, opt, out, check);
    } catch (const std::bad_alloc&) {
        return "out of memory while decoding";
    } catch (const std::exception& e) {
        return e.what();
    }
}

const ImageReaderApi kApi{1, &info, &decode};

} // namespace

} // namespace sandref

extern "C" const sandref::ImageReaderApi* sandref_image_reader_api_v1() {
    return &sandref::kApi;
}

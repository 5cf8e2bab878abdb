// A stored G-buffer read into the lighting pass's view (relight/gbuffer_import.h,
// docs/relight.md).
#include "sandref/relight/gbuffer_import.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "sandref/compare/compare.h"
#include "sandref/core/error.h"
#include "sandref/core/parallel.h"
#include "sandref/image/exr_read.h"
#include "sandref/image/image.h"
#include "sandref/relight/gbuffer_schema.h"

namespace sandref::relight {

std::string ImportedGBuffer::positionSource() const {
    if (storedPosition) {
        return "stored";
    }
    if (depth == DepthConvention::Window) {
        return "reconstructed";
    }
    return "reconstructed (--depth " + std::string(name(depth)) + ")";
}

namespace {

// The file's channels under our names, through the map (whose keys must be schema channels).
class Channels {
public:
    Channels(const GBufferImage& img, const GBufferImportOptions& opt, DepthConvention depth)
        : mImg(img) {
        if (!opt.map.empty()) {
            mMap = compare::parseChannelMap(opt.map);
        }
        for (const auto& [o, t] : mMap) {
            if (!isSchemaChannel(o)) {
                std::string all;
                for (const std::string& c : schemaChannels()) {
                    all += (all.empty() ? "" : ", ") + c;
                }
                throw InputError("--map " + opt.map + ": '" + o +
                                 "' is not a channel of the G-buffer schema; the channels are " +
                                 all + " (docs/relight.md)");
            }
        }
        // View depth is read from Z (sandref's view depth channel); a map of windowDepth names
        // it too.
        mDepthKey = "windowDepth";
        if (depth == DepthConvention::View) {
            mDepthKey = mapped("Z") || !mapped("windowDepth") ? "Z" : "windowDepth";
            if (mapped("Z") && mapped("windowDepth")) {
                throw InputError("--map " + opt.map +
                                 ": both Z and windowDepth are mapped; with --depth view the "
                                 "depth is read from one channel");
            }
        }
    }
    [[nodiscard]] bool mapped(const std::string& ours) const {
        for (const auto& [o, t] : mMap) {
            if (o == ours) {
                return true;
            }
        }
        return false;
    }
    // The file's name for our channel `ours`.
    [[nodiscard]] std::string fileName(const std::string& ours) const {
        for (const auto& [o, t] : mMap) {
            if (o == ours) {
                return t;
            }
        }
        return ours;
    }
    [[nodiscard]] int find(const std::string& ours) const {
        return mImg.channelIndex(fileName(ours));
    }
    // Our name of the depth channel: Z with --depth view (unless windowDepth is mapped).
    [[nodiscard]] const std::string& depthKey() const { return mDepthKey; }
    // "'X'" with the map's part in it.
    [[nodiscard]] std::string quoted(const std::string& ours) const {
        const std::string f = fileName(ours);
        return "'" + f + "'" + (f == ours ? "" : " (read for " + ours + " through --map)");
    }
    [[nodiscard]] const std::vector<std::pair<std::string, std::string>>& map() const {
        return mMap;
    }

private:
    const GBufferImage& mImg;
    std::vector<std::pair<std::string, std::string>> mMap;
    std::string mDepthKey;
};

std::string pixelText(int x, int y) {
    return "pixel (" + std::to_string(x) + ", " + std::to_string(y) + ")";
}

// Every channel relight needs and the file lacks, in one message: the list, the file's
// channels and the schema table.
class MissingChannels {
public:
    MissingChannels(const Channels& ch, const GBufferImage& img) : mCh(ch), mImg(img) {}
    void add(const std::string& ours, const std::string& what) {
        for (const auto& [o, w] : mMissing) {
            if (o == ours) {
                return;
            }
        }
        mMissing.emplace_back(ours, what);
    }
    // Adds `ours` when the file lacks it; returns whether the file has it.
    bool require(const std::string& ours, const std::string& what) {
        if (mCh.find(ours) >= 0) {
            return true;
        }
        add(ours, what);
        return false;
    }
    void throwIfAny() const {
        if (mMissing.empty()) {
            return;
        }
        std::string list;
        for (const auto& [o, w] : mMissing) {
            list += (list.empty() ? "" : "; ") + mCh.quoted(o) + ": " + w;
        }
        std::string has;
        for (const std::string& c : mImg.fileChannels) {
            has += (has.empty() ? "" : ", ") + c;
        }
        std::string table = schemaTable();
        table.pop_back(); // the error's own line end follows
        throw InputError(mImg.file + ": " +
                         (mMissing.size() == 1
                              ? "no channel "
                              : std::to_string(mMissing.size()) + " channels missing: ") +
                         list + "\nthe file's channels: " + has +
                         "\nthe G-buffer schema (docs/relight.md; --map OURS=THEIRS reads OURS "
                         "from the file's THEIRS):\n" +
                         table);
    }

private:
    const Channels& mCh;
    const GBufferImage& mImg;
    std::vector<std::pair<std::string, std::string>> mMissing;
};

} // namespace

int GBufferImage::channelIndex(const std::string& name) const noexcept {
    const auto it = std::find(channels.begin(), channels.end(), name);
    return it == channels.end() ? -1 : static_cast<int>(it - channels.begin());
}

GBufferImage readGBufferFile(const std::string& path, const GBufferImportOptions& opt) {
    // Only the schema's channels (under the file's names through --map) are decoded: a GPU dump
    // or sandref's own EXR holds many more (docs/relight.md).
    std::vector<std::string> wanted = schemaChannels();
    if (!opt.map.empty()) {
        for (const auto& [ours, theirs] : compare::parseChannelMap(opt.map)) {
            wanted.push_back(theirs);
        }
    }
    GBufferImage img;
    img.file = path;
    if (ExrChannelRead exr; readExrFloatChannels(path, wanted, activeThreadCount(), exr)) {
        img.width = exr.width;
        img.height = exr.height;
        img.x0 = exr.x0;
        img.y0 = exr.y0;
        img.fullWidth = exr.fullWidth;
        img.fullHeight = exr.fullHeight;
        img.channels = std::move(exr.channels);
        img.fileChannels = std::move(exr.fileChannels);
        img.values = std::move(exr.values);
    } else {
        Image read = readImage(path, EncodingOverride::FromFile, "--test-encoding", &wanted);
        if (read.encoded) {
            throw InputError(path + ": stores integer pixels; a G-buffer must be a float (or "
                                    "half) image such as an EXR");
        }
        img.width = read.width;
        img.height = read.height;
        img.x0 = read.x0;
        img.y0 = read.y0;
        img.fullWidth = read.fullWidth;
        img.fullHeight = read.fullHeight;
        img.channels = read.channels;
        img.fileChannels = read.fileChannels.empty() ? read.channels : read.fileChannels;
        resizeForOverwrite(img.values, read.values.size());
        std::copy(read.values.begin(), read.values.end(), img.values.begin());
    }
    Image window; // the window alone, for its test and its description
    window.width = img.width;
    window.height = img.height;
    window.x0 = img.x0;
    window.y0 = img.y0;
    window.fullWidth = img.fullWidth;
    window.fullHeight = img.fullHeight;
    if (window.isRegion()) {
        // Its size is not the frame's: relit as a frame of its own, every pixel would move.
        throw InputError(path + ": holds " + windowText(window) +
                         "; a G-buffer must be the whole frame (sandref merge joins regions, "
                         "docs/regions.md)");
    }
    if (opt.flipY) {
        const std::size_t row = static_cast<std::size_t>(img.width) * img.channels.size();
        float* v = img.values.data();
        parallelFor(0, img.height / 2, [&](int y) {
            std::swap_ranges(v + row * static_cast<std::size_t>(y),
                             v + row * static_cast<std::size_t>(y + 1),
                             v + row * static_cast<std::size_t>(img.height - 1 - y));
        });
    }
    return img;
}

ImportedGBuffer importGBuffer(GBufferImage image, const Scene& scene, const FrameNeeds& needs,
                              const GBufferImportOptions& opt) {
    ImportedGBuffer g;
    g.image = std::move(image);
    g.depth = depthConvention(opt.depth);
    g.normals = normalEncoding(opt.normalEncoding);
    const GBufferImage& img = g.image;
    const Channels ch(img, opt, g.depth);
    const std::size_t nc = img.channels.size();
    const std::size_t n = img.pixels();
    GBufferView& v = g.view;
    v.width = img.width;
    v.height = img.height;
    if (scene.render.width != img.width || scene.render.height != img.height) {
        throw InputError(img.file + ": the G-buffer is " + std::to_string(img.width) + "x" +
                         std::to_string(img.height) + ", the scene renders " +
                         std::to_string(scene.render.width) + "x" +
                         std::to_string(scene.render.height));
    }
    static constexpr const char* kXYZ[3] = {"X", "Y", "Z"};
    static constexpr const char* kRGB[3] = {"R", "G", "B"};
    const auto names3 = [](const std::string& prefix, const char* const(&names)[3]) {
        return std::array<std::string, 3>{prefix + names[0], prefix + names[1], prefix + names[2]};
    };
    const std::array<std::string, 3> pNames = names3("P.", kXYZ);
    const std::array<std::string, 3> nNames = names3("Nshade.", kXYZ);
    const std::array<std::string, 3> aNames = names3("albedo.", kRGB);
    const std::string& depthKey = ch.depthKey();
    const std::size_t materials = scene.materials.size();

    // What the file must hold, all checked before one message lists what it lacks.
    MissingChannels missing(ch, img);
    int pFound = 0;
    for (const std::string& p : pNames) {
        pFound += ch.find(p) >= 0 ? 1 : 0;
    }
    g.storedPosition = opt.position != "reconstruct" && (pFound == 3 || opt.position == "stored");
    if (opt.position == "stored" || (opt.position == "auto" && pFound > 0)) {
        for (const std::string& p : pNames) {
            missing.require(p, "the world position");
        }
    }
    const bool hasDepth = ch.find(depthKey) >= 0;
    const bool hasId = ch.find("materialId") >= 0;
    if (!g.storedPosition) {
        missing.require(
            depthKey, std::string(g.depth == DepthConvention::View
                                      ? "the view depth (--depth view)"
                                      : "the depth (--depth " + std::string(name(g.depth)) + ")") +
                          ", needed to reconstruct the position (no P.X, P.Y, P.Z, "
                          "or --position reconstruct)");
    }
    const int normalCount = twoChannels(g.normals) ? 2 : 3;
    for (int i = 0; i < normalCount; ++i) {
        std::string what = "the shading normal";
        if (i == 2 && ch.find(nNames[0]) >= 0 && ch.find(nNames[1]) >= 0) {
            what += " (two channels only: octahedral? --normal-encoding octahedral or "
                    "octahedral-unorm)";
        }
        missing.require(nNames[static_cast<std::size_t>(i)], what);
    }
    for (const std::string& a : aNames) {
        missing.require(a, "the albedo");
    }
    if (needs.shadingReadsRoughness) {
        missing.require("roughness", "the roughness (an Oren-Nayar material's diffuse reads it)");
    }
    if (needs.shadingReadsSparkle) {
        missing.require("sparkleValue", "the sparkle value (a material's sparkle layer reads it)");
    }
    if (materials != 1) {
        missing.require("materialId", "the material index (the scene has " +
                                          std::to_string(materials) + " materials)");
    } else if (!hasId && !hasDepth) {
        missing.require("A", "coverage (no materialId and no depth channel; A >= 0.5 marks a "
                             "drawn pixel)");
    }
    // A name the map gives must be in the file, whether or not this scene reads the channel.
    for (const auto& [ours, theirs] : ch.map()) {
        if (img.channelIndex(theirs) < 0) {
            missing.add(ours, "named by --map");
        }
    }
    missing.throwIfAny();

    const auto channel = [&](const std::string& ours) {
        const int k = ch.find(ours);
        if (k < 0) {
            return GBufferChannel{};
        }
        g.read.push_back(img.channels[static_cast<std::size_t>(k)]);
        return GBufferChannel{img.values.data() + static_cast<std::size_t>(k), nc};
    };
    if (g.storedPosition) {
        for (std::size_t c = 0; c < 3; ++c) {
            v.position[c] = channel(pNames[c]);
        }
    }
    g.depthChannel = ch.find(depthKey);
    const GBufferChannel depth = channel(depthKey);
    if (g.depth == DepthConvention::Window) {
        v.windowDepth = depth; // the lighting pass reconstructs P by spec §2's float chain
    }
    for (std::size_t c = 0; c < 3; ++c) {
        g.normalChannels[c] = ch.find(nNames[c]); // Z too when octahedral: the check's hint
    }
    v.albedo = {channel(aNames[0]), channel(aNames[1]), channel(aNames[2])};
    v.roughness = needs.shadingReadsRoughness ? channel("roughness") : GBufferChannel{};
    v.sparkle = needs.shadingReadsSparkle ? channel("sparkleValue") : GBufferChannel{};
    v.sandMask = channel("sandMask");

    // Normals: signed as stored; unorm decoded in place (n = 2 c - 1 in float); octahedral
    // decoded into a plane of their own.
    if (twoChannels(g.normals)) {
        const GBufferChannel a = channel(nNames[0]), b = channel(nNames[1]);
        g.normal.resize(3 * n);
        parallelFor(0, static_cast<int>(img.height), [&](int y) {
            for (std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(v.width),
                             e = i + static_cast<std::size_t>(v.width);
                 i < e; ++i) {
                const Vec3 d = decodeNormal(g.normals, a.at(i), b.at(i), 0.0f);
                g.normal[3 * i] = d.x;
                g.normal[3 * i + 1] = d.y;
                g.normal[3 * i + 2] = d.z;
            }
        });
        for (std::size_t c = 0; c < 3; ++c) {
            v.normal[c] = GBufferChannel{g.normal.data() + c, 3};
        }
    } else {
        for (std::size_t c = 0; c < 3; ++c) {
            v.normal[c] = channel(nNames[c]);
        }
        if (g.normals == NormalEncoding::Unorm) {
            for (const GBufferChannel& c : v.normal) {
                float* p = g.image.values.data() + (c.data - img.values.data());
                for (std::size_t i = 0; i < n; ++i) {
                    p[i * nc] = 2.0f * p[i * nc] - 1.0f;
                }
            }
        }
    }

    // Coverage: the material id; without one (a single-material scene only) the depth's
    // cleared value marks what is not drawn, or A < 0.5 when the file has no depth.
    g.material.assign(n, GBuffer::kNoMaterial);
    if (hasId) {
        const GBufferChannel id = channel("materialId");
        for (std::size_t i = 0; i < n; ++i) {
            const float f = id.at(i);
            if (f == -1.0f) {
                continue;
            }
            if (!(f >= 0.0f && f < static_cast<float>(materials) && std::floor(f) == f)) {
                throw InputError(
                    img.file + ": channel '" + ch.fileName("materialId") + "', " +
                    pixelText(static_cast<int>(i % static_cast<std::size_t>(v.width)),
                              static_cast<int>(i / static_cast<std::size_t>(v.width))) +
                    ": " + std::to_string(f) + " is not -1 or a material index 0.." +
                    std::to_string(materials - 1));
            }
            g.material[i] = static_cast<std::uint16_t>(f);
        }
    } else if (depth.present()) {
        for (std::size_t i = 0; i < n; ++i) {
            if (depthCovered(g.depth, depth.at(i))) {
                g.material[i] = 0;
            }
        }
    } else {
        const GBufferChannel cover = channel("A");
        for (std::size_t i = 0; i < n; ++i) {
            if (cover.at(i) >= 0.5f) {
                g.material[i] = 0;
            }
        }
    }
    v.material = g.material.data();

    // A depth in another convention: the position of every drawn pixel computed here, in
    // double, and rounded once (docs/relight.md, "Depth").
    if (!g.storedPosition && g.depth != DepthConvention::Window) {
        const CameraSetup cam = makeCameraSetup(scene.camera, img.width, img.height);
        const double nearZ = scene.camera.near, farZ = scene.camera.far;
        g.position.assign(3 * n, 0.0f);
        parallelFor(0, static_cast<int>(img.height), [&](int y) {
            for (int x = 0; x < img.width; ++x) {
                const std::size_t i = v.index(x, y);
                if (g.material[i] == GBuffer::kNoMaterial) {
                    continue;
                }
                const double Z = viewDepth(g.depth, static_cast<double>(depth.at(i)), nearZ, farZ);
                const Vec3 P(pointAtViewDepth(cam, x, y, Z));
                g.position[3 * i] = P.x;
                g.position[3 * i + 1] = P.y;
                g.position[3 * i + 2] = P.z;
            }
        });
        for (std::size_t c = 0; c < 3; ++c) {
            v.position[c] = GBufferChannel{g.position.data() + c, 3};
        }
    }

    // The mask must agree with the materials: the lighting pass shades M = 1 with the material's
    // sand terms, and the scene decides which layers a frame has.
    if (v.sandMask.present()) {
        for (std::size_t i = 0; i < n; ++i) {
            const std::uint16_t m = g.material[i];
            if (m == GBuffer::kNoMaterial) {
                continue;
            }
            const bool sand = v.sandMask.at(i) >= 0.5f;
            if (sand != needs.shading[m].sand) {
                throw InputError(
                    img.file + ": channel '" + ch.fileName("sandMask") + "', " +
                    pixelText(static_cast<int>(i % static_cast<std::size_t>(v.width)),
                              static_cast<int>(i / static_cast<std::size_t>(v.width))) +
                    ": " + (sand ? "1" : "0") + " but material '" + scene.materials[m].name +
                    "' is " + (needs.shading[m].sand ? "" : "not ") + "sand");
            }
        }
    }
    return g;
}

} // namespace sandref::relight

// A stored G-buffer read into the lighting pass's view (gbuffer_import.h, docs/relight.md).
#include "gbuffer_import.h"

#include <cmath>
#include <utility>

#include "cli_common.h"
#include "sandref/compare/compare.h"
#include "sandref/core/error.h"

namespace sandref::cli {

void GBufferImportOptions::addTo(CLI::App& app, CLI::Option* needed) {
    CLI::Option* const opts[] = {
        app.add_option("--map", map,
                       "Read channels under other names: OURS=THEIRS,... or a JSON file "
                       "(as sandref diff --map)"),
        app.add_option("--normal-encoding", normalEncoding,
                       "Shading normals stored as signed n, or unorm n * 0.5 + 0.5")
            ->check(CLI::IsMember({"signed", "unorm"})),
        app.add_flag("--flip-y", flipY, "The file's first row is the bottom of the picture (GL)"),
        app.add_option("--position", position,
                       "World position: auto (P.* when present, else from windowDepth), stored "
                       "(P.*) or reconstruct (from windowDepth)")
            ->check(CLI::IsMember({"auto", "stored", "reconstruct"}))};
    if (needed != nullptr) {
        for (CLI::Option* o : opts) {
            o->needs(needed);
        }
    }
}

namespace {

// The file's channels under our names, through the map.
class Channels {
public:
    Channels(const compare::Image& img, const GBufferImportOptions& opt) : mImg(img) {
        if (!opt.map.empty()) {
            mMap = compare::parseChannelMap(opt.map);
        }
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
    // "no channel 'X'" with the map's part in it.
    [[nodiscard]] std::string missing(const std::string& ours, const std::string& what) const {
        const std::string f = fileName(ours);
        return mImg.file + ": no channel '" + f + "'" +
               (f == ours ? "" : " (read for " + ours + " through --map)") + ": " + what;
    }

private:
    const compare::Image& mImg;
    std::vector<std::pair<std::string, std::string>> mMap;
};

std::string pixelText(int x, int y) {
    return "pixel (" + std::to_string(x) + ", " + std::to_string(y) + ")";
}

} // namespace

compare::Image readGBufferFile(const std::string& path, const GBufferImportOptions& opt) {
    compare::Image img = compare::readImage(path);
    if (img.encoded) {
        throw InputError(path + ": stores integer pixels; a G-buffer must be a float (or half) "
                                "image such as an EXR");
    }
    if (opt.flipY) {
        compare::flipVertically(img);
    }
    return img;
}

Scene loadReplayScene(const SceneOptions& so, const compare::Image& image) {
    bool sized = so.width.has_value() || so.height.has_value();
    for (const std::string& s : so.sets) {
        sized = sized || s.starts_with("render.width=") || s.starts_with("render.height=");
    }
    if (sized) {
        Scene scene = so.load();
        requireOneSample(scene, "a stored G-buffer holds");
        if (scene.render.width != image.width || scene.render.height != image.height) {
            throw InputError(image.file + ": the G-buffer is " + std::to_string(image.width) + "x" +
                             std::to_string(image.height) + ", the render size given is " +
                             std::to_string(scene.render.width) + "x" +
                             std::to_string(scene.render.height));
        }
        return scene;
    }
    const std::string from = image.file + " (the G-buffer's size)";
    Scene scene = so.load(true, {{"render.width", std::to_string(image.width), from},
                                 {"render.height", std::to_string(image.height), from}});
    requireOneSample(scene, "a stored G-buffer holds");
    return scene;
}

ImportedGBuffer importGBuffer(compare::Image image, const Scene& scene, const FrameNeeds& needs,
                              const GBufferImportOptions& opt) {
    ImportedGBuffer g;
    g.image = std::move(image);
    const compare::Image& img = g.image;
    const Channels ch(img, opt);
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
    const auto channel = [&](int index) {
        return GBufferChannel{img.values.data() + static_cast<std::size_t>(index), nc};
    };
    // One channel: required (an error naming it when absent) or optional.
    const auto one = [&](const std::string& ours, bool required, const std::string& what) {
        const int k = ch.find(ours);
        if (k < 0) {
            if (required) {
                throw InputError(ch.missing(ours, what));
            }
            return GBufferChannel{};
        }
        g.read.push_back(img.channels[static_cast<std::size_t>(k)]);
        return channel(k);
    };
    // Three channels: all required, or all or none when optional.
    const auto three = [&](const std::string& prefix, const char* const(&names)[3], bool required,
                           const std::string& what) {
        std::array<GBufferChannel, 3> c{};
        int found = 0;
        for (int i = 0; i < 3; ++i) {
            found += ch.find(prefix + names[i]) >= 0 ? 1 : 0;
        }
        if (found == 0 && !required) {
            return c;
        }
        for (int i = 0; i < 3; ++i) {
            c[static_cast<std::size_t>(i)] = one(prefix + names[i], true, what);
        }
        return c;
    };
    static constexpr const char* kXYZ[3] = {"X", "Y", "Z"};
    static constexpr const char* kRGB[3] = {"R", "G", "B"};

    // Position: stored P.* (preferred, spec §2) or reconstructed from the window depth.
    const bool wantStored = opt.position != "reconstruct";
    v.position = wantStored ? three("P.", kXYZ, opt.position == "stored",
                                    "the world position (--position stored)")
                            : std::array<GBufferChannel, 3>{};
    g.storedPosition = v.hasPosition();
    v.windowDepth = one("windowDepth", !g.storedPosition,
                        g.storedPosition ? ""
                                         : "the window depth, needed to reconstruct the position "
                                           "(no P.X, P.Y, P.Z, or --position reconstruct)");
    v.normal = three("Nshade.", kXYZ, true, "the shading normal");
    v.albedo = three("albedo.", kRGB, true, "the albedo");
    v.roughness = one("roughness", needs.shadingReadsRoughness,
                      "the roughness (an Oren-Nayar material's diffuse reads it)");
    v.sparkle = one("sparkleValue", needs.shadingReadsSparkle,
                    "the sparkle value (a material's sparkle layer reads it)");
    v.sandMask = one("sandMask", false, "");

    // Signed normals from unorm ones, in place: n = 2 c - 1.
    if (opt.normalEncoding == "unorm") {
        for (const GBufferChannel& c : v.normal) {
            float* p = g.image.values.data() + (c.data - img.values.data());
            for (std::size_t i = 0; i < n; ++i) {
                p[i * nc] = 2.0f * p[i * nc] - 1.0f;
            }
        }
    }

    // Coverage: the material id; without one (a single-material scene only) windowDepth < 1,
    // or A >= 0.5 when the file has no window depth.
    const std::size_t materials = scene.materials.size();
    g.material.assign(n, GBuffer::kNoMaterial);
    const int kId = ch.find("materialId");
    if (kId >= 0) {
        g.read.push_back(img.channels[static_cast<std::size_t>(kId)]);
        const GBufferChannel id = channel(kId);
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
    } else {
        if (materials != 1) {
            throw InputError(ch.missing("materialId", "the material index (the scene has " +
                                                          std::to_string(materials) +
                                                          " materials)"));
        }
        GBufferChannel cover = v.windowDepth;
        bool byDepth = cover.present();
        if (!byDepth) {
            cover = one("A", true,
                        "coverage (no materialId and no windowDepth; A >= 0.5 marks a drawn "
                        "pixel)");
        }
        for (std::size_t i = 0; i < n; ++i) {
            const float c = cover.at(i);
            if (byDepth ? c < 1.0f : c >= 0.5f) {
                g.material[i] = 0;
            }
        }
    }
    v.material = g.material.data();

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

} // namespace sandref::cli

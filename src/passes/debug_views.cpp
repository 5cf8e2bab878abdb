// The debug views of a frame (passes/debug_views.h; docs/debug-views.md). Every view is made
// after the frame, from what the frame kept: nothing here runs in the per-pixel loops.
#include "sandref/passes/debug_views.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "sandref/core/color_ramp.h"
#include "sandref/core/error.h"
#include "sandref/core/hash.h"
#include "sandref/core/srgb.h"
#include "sandref/core/tiles.h"
#include "sandref/passes/lighting.h"

namespace sandref {

namespace {

// The categorical palette of the level and material views: 16 colours, neighbours far apart
// in hue or lightness, none grey (so neither kDebugBackground nor kDebugNoLookup is mistaken
// for an entry).
constexpr std::array<Rgb8, 16> kPalette{{{0x44, 0x77, 0xAA},
                                         {0xEE, 0x77, 0x33},
                                         {0x22, 0x88, 0x33},
                                         {0xEE, 0x33, 0x77},
                                         {0x33, 0xBB, 0xEE},
                                         {0xCC, 0xBB, 0x44},
                                         {0xAA, 0x33, 0x77},
                                         {0x00, 0x99, 0x88},
                                         {0xCC, 0x33, 0x11},
                                         {0x33, 0x22, 0x88},
                                         {0xDD, 0xCC, 0x77},
                                         {0x99, 0x99, 0x33},
                                         {0x88, 0x22, 0x55},
                                         {0xEE, 0xAA, 0xDD},
                                         {0x66, 0xCC, 0xAA},
                                         {0x77, 0x55, 0x33}}};

std::string hexColor(const Rgb8& c) {
    char b[8];
    std::snprintf(b, sizeof b, "#%02x%02x%02x", c[0], c[1], c[2]);
    return b;
}

std::string num(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.9g", v);
    return b;
}

Rgb8 heat(double t) {
    Rgb8 c{};
    heatColor(t, c.data());
    return c;
}

// 255 x, rounded, for x in [0, 1] (clamped): the code of a value shown as it is.
std::uint8_t code(double x) {
    return static_cast<std::uint8_t>(std::lround(255.0 * std::clamp(x, 0.0, 1.0)));
}

// The robust range of a scalar channel: the 1st and 99th percentiles of its finite values over
// the covered pixels (the order statistics at floor(0.01 (n - 1)) and ceil(0.99 (n - 1))).
struct ValueRange {
    double lo = 0.0, hi = 1.0;
    [[nodiscard]] double at(double v) const noexcept {
        return hi > lo ? std::clamp((v - lo) / (hi - lo), 0.0, 1.0) : 0.5;
    }
};

ValueRange robustRange(std::vector<float> v) {
    if (v.empty()) {
        return {};
    }
    const std::size_t n = v.size();
    const auto ilo = static_cast<std::size_t>(std::floor(0.01 * static_cast<double>(n - 1)));
    const auto ihi = static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(n - 1)));
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(ilo), v.end());
    const double lo = static_cast<double>(v[ilo]);
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(ihi), v.end());
    return {lo, static_cast<double>(v[ihi])};
}

constexpr const char* kRangeRule =
    "1st to 99th percentile of the finite values over covered pixels, clamped; a constant "
    "channel shows the ramp's middle";

struct Canvas {
    const Frame& frame;
    DebugImage img;
    explicit Canvas(const Frame& f, const DebugView& v) : frame(f) {
        img.view = v;
        img.width = f.gbuffer.width;
        img.height = f.gbuffer.height;
        const std::size_t n =
            static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height);
        img.rgb.resize(3 * n);
        for (std::size_t i = 0; i < n; ++i) {
            put(i, kDebugBackground);
        }
        img.text.push_back({"sandref:view", debugViewName(v)});
    }
    [[nodiscard]] std::size_t pixels() const noexcept { return img.rgb.size() / 3; }
    [[nodiscard]] bool covered(std::size_t i) const noexcept { return frame.gbuffer.covered(i); }
    void put(std::size_t i, const Rgb8& c) noexcept {
        std::copy(c.begin(), c.end(), img.rgb.begin() + static_cast<std::ptrdiff_t>(3 * i));
    }
    void note(const char* key, std::string value) { img.text.push_back({key, std::move(value)}); }
};

// One scalar per pixel (stride apart), on the heat ramp over its robust range.
void scalarView(Canvas& c, const float* data, std::size_t stride) {
    std::vector<float> values;
    for (std::size_t i = 0; i < c.pixels(); ++i) {
        if (c.covered(i) && std::isfinite(data[i * stride])) {
            values.push_back(data[i * stride]);
        }
    }
    const ValueRange r = robustRange(std::move(values));
    for (std::size_t i = 0; i < c.pixels(); ++i) {
        if (c.covered(i)) {
            const float v = data[i * stride];
            c.put(i, std::isfinite(v) ? heat(r.at(static_cast<double>(v))) : kDebugNonFinite);
        }
    }
    c.note("sandref:rule",
           std::string("heat ramp (docs/debug-views.md) of the value over ") + kRangeRule);
    c.note("sandref:rangeLo", num(r.lo));
    c.note("sandref:rangeHi", num(r.hi));
}

// `comps` components per pixel, each over its own robust range as one colour channel (uv: red
// and green; P: red, green, blue).
void componentView(Canvas& c, const Buffer<float>& plane, int comps) {
    std::array<ValueRange, 3> r{};
    const auto n = static_cast<std::size_t>(comps);
    for (std::size_t k = 0; k < n; ++k) {
        std::vector<float> values;
        for (std::size_t i = 0; i < c.pixels(); ++i) {
            if (c.covered(i) && std::isfinite(plane[n * i + k])) {
                values.push_back(plane[n * i + k]);
            }
        }
        r[k] = robustRange(std::move(values));
    }
    std::string lo, hi;
    for (std::size_t k = 0; k < n; ++k) {
        lo += (k ? " " : "") + num(r[k].lo);
        hi += (k ? " " : "") + num(r[k].hi);
    }
    for (std::size_t i = 0; i < c.pixels(); ++i) {
        if (!c.covered(i)) {
            continue;
        }
        Rgb8 px{0, 0, 0};
        bool finite = true;
        for (std::size_t k = 0; k < n; ++k) {
            const float v = plane[n * i + k];
            finite = finite && std::isfinite(v);
            px[k] = code(r[k].at(static_cast<double>(v)));
        }
        c.put(i, finite ? px : kDebugNonFinite);
    }
    c.note("sandref:rule", std::string("component k as channel k, 255 (v - lo) / (hi - lo) over ") +
                               kRangeRule + "; blue 0 for two components");
    c.note("sandref:rangeLo", lo);
    c.note("sandref:rangeHi", hi);
}

// A unit vector as 0.5 n + 0.5.
void vectorView(Canvas& c, const Buffer<float>& plane) {
    for (std::size_t i = 0; i < c.pixels(); ++i) {
        if (c.covered(i)) {
            Rgb8 px{};
            for (std::size_t k = 0; k < 3; ++k) {
                px[k] = code(0.5 * static_cast<double>(plane[3 * i + k]) + 0.5);
            }
            c.put(i, px);
        }
    }
    c.note("sandref:rule", "255 (0.5 n + 0.5) per component, rounded");
}

// A colour: linear RGB times 1 / scale, clamped to [0, 1] and sRGB-encoded as the PNG output is.
void colorView(Canvas& c, const float* rgb, double scale, const std::string& rule) {
    for (std::size_t i = 0; i < c.pixels(); ++i) {
        if (c.covered(i)) {
            Rgb8 px{};
            for (std::size_t k = 0; k < 3; ++k) {
                px[k] = rgb != nullptr
                            ? encodeSrgb8Value(static_cast<double>(rgb[3 * i + k]) / scale)
                            : 0;
            }
            c.put(i, px);
        }
    }
    c.note("sandref:rule", rule);
    c.note("sandref:scale", num(scale));
}

// A light layer, tone-mapped: divided by the 99th percentile of the covered pixels' largest
// channel among those that are not black (1 where none is), then clamped and sRGB-encoded.
void layerView(Canvas& c, const Buffer<float>& plane) {
    double scale = 1.0;
    if (!plane.empty()) {
        std::vector<float> peaks;
        for (std::size_t i = 0; i < c.pixels(); ++i) {
            const float m = std::max({plane[3 * i], plane[3 * i + 1], plane[3 * i + 2]});
            if (c.covered(i) && m > 0.0f && std::isfinite(m)) {
                peaks.push_back(m);
            }
        }
        if (!peaks.empty()) {
            scale = robustRange(std::move(peaks)).hi;
        }
    }
    colorView(c, plane.empty() ? nullptr : plane.data(), scale,
              plane.empty() ? "the layer is off in this frame: black"
                            : "linear RGB / scale, clamped to [0, 1], sRGB-encoded; scale = 99th "
                              "percentile of max(R, G, B) over covered pixels where it is > 0");
}

// The map a texture view reads for material `m`: texture, sampler and metres per repeat, and
// whether its lookups run only where the normal has a direction (the normal maps).
struct MapLookup {
    const Texture* tex = nullptr;
    SamplerDesc sampler;
    float tile = 1.0f;
    bool normalMap = false;
};

MapLookup mapOf(const Scene& scene, const PreparedFrame& pf, std::uint16_t mat, DebugMap map) {
    const Material& m = scene.materials[mat];
    const MaterialTextures& t = pf.textures.perMaterial[mat];
    switch (map) {
    case DebugMap::Glitter: return {t.glitter, m.glitter.sampler, m.glitter.map.tile, true};
    case DebugMap::Wavy: return {t.wavy, m.detail.sampler, m.detail.wavy.tile, true};
    case DebugMap::Small:
        return {t.wavy ? t.small : nullptr, m.detail.sampler, m.detail.small.tile, true};
    case DebugMap::Sparkle: return {t.sparkle, m.sparkleMap.sampler, m.sparkleMap.map.tile, false};
    case DebugMap::Albedo:
        return {t.albedo, m.albedoTexture ? m.albedoTexture->sampler : SamplerDesc{}, m.uvScale,
                false};
    case DebugMap::Count: break;
    }
    return {};
}

DebugMap mapOfView(const DebugView& v) noexcept {
    return v.kind == DebugViewKind::GlitterTexel ? DebugMap::Glitter : v.map;
}

void lookupView(Canvas& c, const Scene& scene, const PreparedFrame& pf, const DebugView& v) {
    const GBuffer& gb = c.frame.gbuffer;
    const DebugMap map = mapOfView(v);
    int maxAniso = 1, levels = 0;
    for (std::size_t m = 0; m < scene.materials.size(); ++m) {
        const MapLookup ml = mapOf(scene, pf, static_cast<std::uint16_t>(m), map);
        if (ml.tex != nullptr) {
            maxAniso = std::max(maxAniso, std::clamp(ml.sampler.maxAniso, 1, 16));
            levels = std::max(levels, static_cast<int>(ml.tex->levels.size()));
        }
    }
    for (int y = 0; y < gb.height; ++y) {
        for (int x = 0; x < gb.width; ++x) {
            const std::size_t i = gb.index(x, y);
            if (!gb.covered(i)) {
                continue;
            }
            const DebugLookup l = debugLookupAt(scene, pf, c.frame, map, x, y);
            if (!l.present) {
                c.put(i, kDebugNoLookup);
            } else if (v.kind == DebugViewKind::MipLevel) {
                c.put(i, levelColor(l.choice.level, l.choice.fraction));
            } else if (v.kind == DebugViewKind::AnisoProbes) {
                c.put(i, heat(maxAniso > 1 ? (l.choice.lod.probes - 1.0) / (maxAniso - 1.0) : 0.0));
            } else {
                c.put(i, texelColor(l.texel));
            }
        }
    }
    c.note("sandref:map", debugMapName(map));
    if (v.kind == DebugViewKind::MipLevel) {
        std::string legend;
        for (int l = 0; l < levels; ++l) {
            legend += (l ? ", " : "") + std::to_string(l) + " " + hexColor(levelColor(l, 0.0f));
        }
        c.note("sandref:rule", "palette entry of the first level read, darkened linearly to 60 % "
                               "at blend fraction 1");
        c.note("sandref:legend", legend);
    } else if (v.kind == DebugViewKind::AnisoProbes) {
        c.note("sandref:rule", "heat ramp of (probes - 1) / (maxAniso - 1)");
        c.note("sandref:maxAniso", std::to_string(maxAniso));
    } else {
        c.note("sandref:rule", "colour = 24 bits of a hash of (level, ix, iy) of the texel under "
                               "the lookup's centre at its first level");
    }
}

void lightsView(Canvas& c, const Scene& scene, const PreparedFrame& pf) {
    const GBuffer& gb = c.frame.gbuffer;
    const std::vector<int> counts = tileLightCounts(scene, pf, c.frame);
    const TileGrid grid(gb.width, gb.height, scene.render.tileSize);
    const std::size_t lights = scene.lights.size();
    std::string list;
    for (int t = 0; t < grid.count(); ++t) {
        const Rect r = grid.rect(t);
        const int n = counts[static_cast<std::size_t>(t)];
        list += (t ? " " : "") + std::to_string(n);
        const Rgb8 col = heat(lights > 0 ? n / static_cast<double>(lights) : 0.0);
        for (int y = r.y0; y < r.y1; ++y) {
            for (int x = r.x0; x < r.x1; ++x) {
                const std::size_t i = gb.index(x, y);
                Rgb8 px = n >= 0 && gb.covered(i) ? col : kDebugBackground;
                if (x == r.x0 || y == r.y0) { // the tile grid: its first row and column, dimmed
                    for (auto& k : px) {
                        k = static_cast<std::uint8_t>(k / 2);
                    }
                }
                c.put(i, px);
            }
        }
    }
    c.note("sandref:rule", "heat ramp of kept / lights over the covered pixels of each tile; "
                           "tile borders at half brightness");
    c.note("sandref:lights", std::to_string(lights));
    c.note("sandref:tileSize", std::to_string(scene.render.tileSize));
    c.note("sandref:counts", list);
}

} // namespace

Rgb8 levelColor(int level, float fraction) noexcept {
    const Rgb8& p = kPalette[static_cast<std::size_t>(level) % kPalette.size()];
    const double k = 1.0 - 0.4 * std::clamp(static_cast<double>(fraction), 0.0, 1.0);
    return {static_cast<std::uint8_t>(std::lround(p[0] * k)),
            static_cast<std::uint8_t>(std::lround(p[1] * k)),
            static_cast<std::uint8_t>(std::lround(p[2] * k))};
}

Rgb8 texelColor(const TexelIndex& t) noexcept {
    const std::uint32_t h = pcgHash(
        static_cast<std::uint32_t>(t.ix) ^
        pcgHash(static_cast<std::uint32_t>(t.iy) ^ pcgHash(static_cast<std::uint32_t>(t.level))));
    return {static_cast<std::uint8_t>(h), static_cast<std::uint8_t>(h >> 8),
            static_cast<std::uint8_t>(h >> 16)};
}

DebugLookup debugLookupAt(const Scene& scene, const PreparedFrame& pf, const Frame& frame,
                          DebugMap map, int x, int y) {
    DebugLookup l;
    const GBuffer& gb = frame.gbuffer;
    const std::size_t i = gb.index(x, y);
    if (!gb.covered(i) || gb.uv.empty() || gb.duvdx.empty() || gb.duvdy.empty()) {
        return l;
    }
    const MapLookup ml = mapOf(scene, pf, gb.material[i], map);
    if (ml.tex == nullptr || ml.tex->levels.empty()) {
        return l;
    }
    if (ml.normalMap && gb.normal[3 * i] == 0.0f && gb.normal[3 * i + 1] == 0.0f &&
        gb.normal[3 * i + 2] == 0.0f) {
        return l; // no direction: the resolve made no normal-map lookup (spec §3)
    }
    // The lookup as the resolve formed it: every value times 1 / tile (sampler.h, LookupColumns).
    const float inv = 1.0f / ml.tile;
    const Vec2 uv(gb.uv[2 * i] * inv, gb.uv[2 * i + 1] * inv);
    const Vec2 dx(gb.duvdx[2 * i] * inv, gb.duvdx[2 * i + 1] * inv);
    const Vec2 dy(gb.duvdy[2 * i] * inv, gb.duvdy[2 * i + 1] * inv);
    l.present = true;
    l.choice = chooseLevel(*ml.tex, ml.sampler, dx, dy);
    l.texel = texelAt(*ml.tex, ml.sampler, l.choice.level, uv);
    l.maxAniso = std::clamp(ml.sampler.maxAniso, 1, 16);
    return l;
}

std::vector<int> tileLightCounts(const Scene& scene, const PreparedFrame& pf, const Frame& frame) {
    const GBuffer& gb = frame.gbuffer;
    const LightingFrame lf = makeLightingFrame(scene, pf.needs, frame.camera);
    const GBufferView view = gbufferView(gb);
    const TileGrid grid(gb.width, gb.height, scene.render.tileSize);
    std::vector<int> counts(static_cast<std::size_t>(grid.count()), -1);
    grid.parallelForEach([&](int t, const Rect& r) {
        bool any = false;
        for (int y = r.y0; y < r.y1 && !any; ++y) {
            for (int x = r.x0; x < r.x1 && !any; ++x) {
                any = gb.covered(gb.index(x, y));
            }
        }
        if (any) {
            counts[static_cast<std::size_t>(t)] = static_cast<int>(tileLightsKept(lf, view, r));
        }
    });
    return counts;
}

DebugImage makeDebugView(const Scene& scene, const PreparedFrame& pf, const Frame& frame,
                         const DebugView& v) {
    Canvas c(frame, v);
    const GBuffer& gb = frame.gbuffer;
    const auto need = [&](const Buffer<float>& plane) -> const Buffer<float>& {
        if (plane.empty()) { // FrameNeeds keeps every plane a requested view reads
            throw RenderError("debug view " + debugViewName(v) + ": its plane was not kept");
        }
        return plane;
    };
    switch (v.kind) {
    case DebugViewKind::Z: scalarView(c, need(gb.viewDepth).data(), 1); break;
    case DebugViewKind::N: vectorView(c, need(gb.geoNormal)); break;
    case DebugViewKind::Albedo:
        colorView(c, need(gb.albedo).data(), 1.0, "linear albedo, clamped, sRGB-encoded");
        break;
    case DebugViewKind::Roughness: scalarView(c, need(gb.roughness).data(), 1); break;
    case DebugViewKind::Metalness: scalarView(c, need(gb.metalness).data(), 1); break;
    case DebugViewKind::UV: componentView(c, need(gb.uv), 2); break;
    case DebugViewKind::Diffuse:
    case DebugViewKind::Ocean:
    case DebugViewKind::Glint:
    case DebugViewKind::Sparkle:
    case DebugViewKind::Rim:
        layerView(c, frame.layers.layer[static_cast<std::size_t>(debugViewLayer(v.kind))]);
        break;
    case DebugViewKind::Nshade: vectorView(c, need(gb.normal)); break;
    case DebugViewKind::WindowDepth: scalarView(c, need(gb.depth).data(), 1); break;
    case DebugViewKind::P: componentView(c, need(frame.layers.position), 3); break;
    case DebugViewKind::MaterialId:
        for (std::size_t i = 0; i < c.pixels(); ++i) {
            if (gb.covered(i)) {
                c.put(i, kPalette[gb.material[i] % kPalette.size()]);
            }
        }
        c.note("sandref:rule", "palette entry (docs/debug-views.md) of the material index mod 16");
        break;
    case DebugViewKind::SparkleValue: scalarView(c, need(gb.sparkle).data(), 1); break;
    case DebugViewKind::SandMask: scalarView(c, need(gb.sandMask).data(), 1); break;
    case DebugViewKind::MipLevel:
    case DebugViewKind::AnisoProbes:
    case DebugViewKind::GlitterTexel:
        need(gb.uv);
        need(gb.duvdx);
        lookupView(c, scene, pf, v);
        break;
    case DebugViewKind::LightsPerTile: lightsView(c, scene, pf); break;
    case DebugViewKind::Count: break;
    }
    return std::move(c.img);
}

std::string debugViewPath(const std::string& png, const DebugView& v) {
    std::string name = debugViewName(v);
    std::replace(name.begin(), name.end(), ':', '-');
    std::filesystem::path p(png);
    p.replace_extension();
    return p.string() + ".debug-" + name + ".png";
}

void writeDebugViewFile(const std::string& file, const std::string& display,
                        const DebugImage& image) {
    PngImage png;
    png.width = image.width;
    png.height = image.height;
    png.channels = 3;
    png.pixels = image.rgb.data();
    png.text = image.text;
    png.what = "debug view";
    writePngFile(file, display, png);
}

} // namespace sandref

// Tile reuse (ConstantTile): the constant tiles of a supersampled frame's first view, and their
// values copied into the later views whose tile has the same inputs.
#include "tile_reuse.h"

#include <algorithm>
#include <bit>

namespace sandref::detail {

namespace {

// The lighting inputs of tile r when every pixel has the same ones (else false), into `key`.
template <typename T>
bool constantInputs(const GBufferViewT<T>& v, const LightingFrameT<T>& lf, const Rect& r,
                    ConstantTile& key) {
    using View = GBufferViewT<T>;
    bool first = true;
    for (int y = r.y0; y < r.y1; ++y) {
        for (int x = r.x0; x < r.x1; ++x) {
            const std::size_t i = v.index(x, y);
            const std::uint16_t mat = v.material[i];
            if (mat == GBuffer::kNoMaterial) {
                return false;
            }
            const auto ch = [i](const GBufferChannelT<T>& c, float absent) {
                return std::bit_cast<std::uint64_t>(c.present() ? static_cast<double>(c.at(i))
                                                                : static_cast<double>(absent));
            };
            const bool sand =
                v.sandMask.present() ? v.sandMask.at(i) >= T(0.5) : lf.materials[mat].sand;
            const std::array<std::uint64_t, 9> in{sand ? 1u : 0u,
                                                  ch(v.normal[0], View::kAbsentNormal),
                                                  ch(v.normal[1], View::kAbsentNormal),
                                                  ch(v.normal[2], View::kAbsentNormal),
                                                  ch(v.albedo[0], View::kAbsentAlbedo),
                                                  ch(v.albedo[1], View::kAbsentAlbedo),
                                                  ch(v.albedo[2], View::kAbsentAlbedo),
                                                  ch(v.roughness, View::kAbsentRoughness),
                                                  ch(v.sparkle, View::kAbsentSparkle)};
            if (first) {
                key.material = mat;
                key.inputs = in;
                first = false;
            } else if (mat != key.material || in != key.inputs) {
                return false;
            }
        }
    }
    return !first;
}

// The values of tile r's first pixel (all pixels of a constant tile have them) into `key`
// (store), or `key`'s values into every pixel of r.
template <typename T>
void tileValues(LayerBuffersT<T>& layers, const Rect& r, ConstantTile& key, bool store) {
    const auto each = [&](auto&& f) {
        std::size_t k = 0;
        f(layers.beauty, 4, k);
        k += 4;
        for (Buffer<T>& plane : layers.layer) {
            if (!plane.empty()) {
                f(plane, 3, k);
            }
            k += 3;
        }
    };
    if (store) {
        const std::size_t i = layers.index(r.x0, r.y0);
        each([&](Buffer<T>& p, std::size_t c, std::size_t k) {
            for (std::size_t j = 0; j < c; ++j) {
                key.values[k + j] = static_cast<double>(p[c * i + j]);
            }
        });
        return;
    }
    for (int y = r.y0; y < r.y1; ++y) {
        for (int x = r.x0; x < r.x1; ++x) {
            const std::size_t i = layers.index(x, y);
            each([&](Buffer<T>& p, std::size_t c, std::size_t k) {
                for (std::size_t j = 0; j < c; ++j) {
                    p[c * i + j] = static_cast<T>(key.values[k + j]);
                }
            });
        }
    }
}

} // namespace

template <typename T>
bool readsViewOrPosition(const LightingFrameT<T>& lf, const ConstantTile& key) {
    const MaterialTerms<T>& m = lf.materials[key.material].of(key.inputs[0] != 0);
    return m.readsViewOrPosition() ||
           !std::all_of(lf.lights.begin(), lf.lights.end(), [](const FrameLightT<T>& l) {
               return l.light.type == LightType::Directional;
           });
}
template bool readsViewOrPosition(const LightingFrame&, const ConstantTile&);
template bool readsViewOrPosition(const LightingFrameD&, const ConstantTile&);

template <typename T>
bool shadeOrReuse(const LightingFrameT<T>& lf, const GBufferViewT<T>& v, const Rect& r,
                  LayerBuffersT<T>& layers, LightingCounts& counts, const Vec3& background,
                  ConstantTile* constant, bool firstView) {
    if (constant != nullptr && !firstView && constant->valid) {
        ConstantTile now;
        if (constantInputs(v, lf, r, now) && now.material == constant->material &&
            now.inputs == constant->inputs) {
            tileValues(layers, r, *constant, false);
            return true;
        }
    }
    shadeTile(lf, v, r, layers, counts, &background);
    if (constant != nullptr && firstView) {
        constant->valid =
            constantInputs(v, lf, r, *constant) && !readsViewOrPosition(lf, *constant);
        if (constant->valid) {
            tileValues(layers, r, *constant, true);
        }
    }
    return false;
}
template bool shadeOrReuse(const LightingFrame&, const GBufferViewT<float>&, const Rect&,
                           LayerBuffersT<float>&, LightingCounts&, const Vec3&, ConstantTile*,
                           bool);
template bool shadeOrReuse(const LightingFrameD&, const GBufferViewT<double>&, const Rect&,
                           LayerBuffersT<double>&, LightingCounts&, const Vec3&, ConstantTile*,
                           bool);

} // namespace sandref::detail

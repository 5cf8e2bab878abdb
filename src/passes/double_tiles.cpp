// The double pipeline's tile adapters: double windows sized, float tiles widened, double tiles
// rounded back into the frame.
#include "double_tiles.h"

#include <algorithm>
#include <array>
#include <utility>

namespace sandref::detail {

// Sizes l as the window r of layer buffers with the planes `like` has (keeping its memory).
void sizeLayerWindow(LayerBuffersT<double>& l, const Rect& r, const LayerBuffers& like) {
    const int w = r.width(), h = r.height();
    l.width = w;
    l.height = h;
    l.originX = r.x0;
    l.originY = r.y0;
    const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    resizeForOverwrite(l.beauty, 4 * n);
    for (std::size_t k = 0; k < l.layer.size(); ++k) {
        if (like.layer[k].empty()) {
            l.layer[k].clear();
        } else {
            resizeForOverwrite(l.layer[k], 3 * n);
        }
    }
    if (like.position.empty()) {
        l.position.clear();
    } else {
        resizeForOverwrite(l.position, 3 * n);
    }
}

// Sizes t for tile r with the frame's G-buffer planes and layer planes (keeping its memory).
void sizeDoubleTile(DoubleTile& t, const Rect& r, const GBufferLayout& layout,
                    const LayerBuffers& like) {
    t.gbuffer.allocate(r.width(), r.height(), layout, /*fill=*/false);
    t.gbuffer.originX = r.x0;
    t.gbuffer.originY = r.y0;
    sizeLayerWindow(t.layers, r, like);
}

namespace {

// Rect r of a double plane (c values per pixel, pixel (x, y) at from.index(x, y)) rounded to
// float into the same rect of a frame plane (at to.index(x, y)).
template <class From, class To>
void roundRect(const double* src, const From& from, float* dst, const To& to, std::size_t c,
               const Rect& r) {
    const std::size_t len = c * static_cast<std::size_t>(r.width());
    for (int y = r.y0; y < r.y1; ++y) {
        const double* s = src + c * from.index(r.x0, y);
        float* d = dst + c * to.index(r.x0, y);
        for (std::size_t i = 0; i < len; ++i) {
            d[i] = static_cast<float>(s[i]);
        }
    }
}

} // namespace

void roundPosition(const LayerBuffersT<double>& from, const Rect& r, LayerBuffers& to) {
    if (!to.position.empty()) {
        roundRect(from.position.data(), from, to.position.data(), to, 3, r);
    }
}

GBufferViewT<double> widenTile(const GBufferView& v, const Rect& r, WidenedTile& t) {
    GBufferViewT<double> d;
    d.width = r.width();
    d.height = r.height();
    d.originX = r.x0;
    d.originY = r.y0;
    const std::size_t n = static_cast<std::size_t>(d.width) * static_cast<std::size_t>(d.height);
    t.material.resize(n);
    // The present channels, at most 13: depth, P, N, albedo (3 each), roughness, sparkle, M.
    std::array<std::pair<const GBufferChannel*, GBufferChannelT<double>*>, 13> ch{};
    std::size_t nch = 0;
    const auto add = [&](const GBufferChannel& c, GBufferChannelT<double>& dc) {
        if (c.present()) {
            ch[nch++] = {&c, &dc};
        }
    };
    add(v.windowDepth, d.windowDepth);
    for (std::size_t k = 0; k < 3; ++k) {
        add(v.position[k], d.position[k]);
        add(v.normal[k], d.normal[k]);
        add(v.albedo[k], d.albedo[k]);
    }
    add(v.roughness, d.roughness);
    add(v.sparkle, d.sparkle);
    add(v.sandMask, d.sandMask);
    t.values.resize(n * nch);
    for (std::size_t k = 0; k < nch; ++k) {
        *ch[k].second = GBufferChannelT<double>{t.values.data() + k * n, 1};
    }
    for (int y = r.y0; y < r.y1; ++y) {
        for (int x = r.x0; x < r.x1; ++x) {
            const std::size_t i = v.index(x, y), j = d.index(x, y);
            t.material[j] = v.material[i];
            for (std::size_t k = 0; k < nch; ++k) {
                t.values[k * n + j] = static_cast<double>(ch[k].first->at(i));
            }
        }
    }
    d.material = t.material.data();
    return d;
}

void roundDoubleTile(const DoubleTile& t, const Rect& r, Frame& frame) {
    GBuffer& gb = frame.gbuffer;
    // The planes in forEachFloatPlane's order, the same for both (one layout).
    std::array<const double*, 16> from{};
    std::size_t k = 0;
    GBufferT<double>::forEachFloatPlane(t.gbuffer, gb.layout,
                                        [&](const Buffer<double>& v, bool on, std::size_t, double) {
                                            from[k++] = on ? v.data() : nullptr;
                                        });
    k = 0;
    GBuffer::forEachFloatPlane(gb, gb.layout, [&](Buffer<float>& v, bool on, std::size_t c, float) {
        if (on) {
            roundRect(from[k], t.gbuffer, v.data(), gb, c, r);
        }
        ++k;
    });
    const std::size_t w = static_cast<std::size_t>(r.width());
    for (int y = r.y0; y < r.y1; ++y) {
        std::copy_n(t.gbuffer.material.data() + t.gbuffer.index(r.x0, y), w,
                    gb.material.data() + gb.index(r.x0, y));
    }
    roundPosition(t.layers, r, frame.layers);
}

} // namespace sandref::detail

#include "sandref/gbuffer/gbuffer.h"
#include "sandref/core/parallel.h"

#include <algorithm>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace sandref {

void GBuffer::allocate(int w, int h, const GBufferLayout& l, bool fill) {
    width = w;
    height = h;
    originX = 0;
    originY = 0;
    layout = l;
    const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    // Planes in use are resized (keeping an earlier frame's memory) and then filled in
    // parallel: at 1080p the planes hold ~100 MB, a single-threaded fill cost ~10 ms.
    struct Fill {
        float* data;
        std::size_t comps;
        float value;
    };
    std::vector<Fill> fills;
    forEachFloatPlane(*this, l,
                      [n, &fills](Buffer<float>& v, bool on, std::size_t comps, float empty) {
                          if (on) {
                              resizeForOverwrite(v, n * comps); // filled below or by fillRect
                              fills.push_back({v.data(), comps, empty});
                          } else {
                              v.clear();
                              v.shrink_to_fit(); // a plane this frame does not need holds no memory
                          }
                      });
    resizeForOverwrite(material, n);
    if (!fill) {
        return;
    }
    parallelFor(tbb::blocked_range<std::size_t>(0, n, 65536),
                [&](const tbb::blocked_range<std::size_t>& r) {
                    std::fill(material.begin() + static_cast<std::ptrdiff_t>(r.begin()),
                              material.begin() + static_cast<std::ptrdiff_t>(r.end()), kNoMaterial);
                    for (const Fill& f : fills) {
                        std::fill(f.data + f.comps * r.begin(), f.data + f.comps * r.end(),
                                  f.value);
                    }
                });
}

void GBuffer::fillRect(const Rect& r) {
    if (r.empty()) {
        return;
    }
    const auto w = static_cast<std::size_t>(r.width());
    for (int y = r.y0; y < r.y1; ++y) {
        const std::size_t i = index(r.x0, y);
        std::fill_n(material.begin() + static_cast<std::ptrdiff_t>(i), w, kNoMaterial);
    }
    forEachFloatPlane(*this, layout,
                      [&](Buffer<float>& v, bool on, std::size_t comps, float empty) {
                          if (!on) {
                              return;
                          }
                          for (int y = r.y0; y < r.y1; ++y) {
                              std::fill_n(v.data() + comps * index(r.x0, y), comps * w, empty);
                          }
                      });
}

std::size_t GBuffer::bytes() const noexcept {
    std::size_t b = material.size() * sizeof(std::uint16_t);
    forEachFloatPlane(*this, layout, [&b](const Buffer<float>& v, bool, std::size_t, float) {
        b += v.size() * sizeof(float);
    });
    return b;
}

} // namespace sandref

#include "sandref/gbuffer/gbuffer.h"
#include "sandref/core/parallel.h"

#include <algorithm>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace sandref {

template <typename T>
void GBufferT<T>::allocate(int w, int h, const GBufferLayout& l, bool fill) {
    width = w;
    height = h;
    originX = 0;
    originY = 0;
    layout = l;
    const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    // Planes in use are resized (keeping an earlier frame's memory; every value is written by
    // fillRect before it is read), the others freed.
    forEachFloatPlane(*this, l, [n](auto& v, bool on, std::size_t comps, T) {
        if (on) {
            resizeForOverwrite(v, n * comps);
        } else {
            v.clear();
            v.shrink_to_fit(); // a plane this frame does not need holds no memory
        }
    });
    resizeForOverwrite(material, n);
    if (fill) {
        // Bands of rows in parallel: at 1080p the planes hold ~60-150 MB, a single-threaded
        // fill cost ~10 ms.
        parallelFor(tbb::blocked_range<int>(0, h, 16), [&](const tbb::blocked_range<int>& r) {
            fillRect(Rect{0, r.begin(), w, r.end()});
        });
    }
}

template <typename T>
void GBufferT<T>::fillRect(const Rect& r, bool constantPlanes) {
    if (r.empty()) {
        return;
    }
    const auto w = static_cast<std::size_t>(r.width());
    for (int y = r.y0; y < r.y1; ++y) {
        const std::size_t i = index(r.x0, y);
        std::fill_n(material.begin() + static_cast<std::ptrdiff_t>(i), w, kNoMaterial);
    }
    forEachFloatPlane(*this, layout, [&](auto& v, bool on, std::size_t comps, T empty) {
        if (!on || (!constantPlanes && isConstantPlane(v))) {
            return;
        }
        for (int y = r.y0; y < r.y1; ++y) {
            std::fill_n(v.data() + comps * index(r.x0, y), comps * w, empty);
        }
    });
}

template <typename T>
std::size_t GBufferT<T>::bytes() const noexcept {
    std::size_t b = material.size() * sizeof(std::uint16_t);
    forEachFloatPlane(*this, layout,
                      [&b](const auto& v, bool, std::size_t, T) { b += v.size() * sizeof(T); });
    return b;
}

template struct GBufferT<float>;
template struct GBufferT<double>;

} // namespace sandref

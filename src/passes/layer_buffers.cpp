// The lighting pass's layer buffers (LayerBuffers): sized for a frame, and the nothing-drawn
// values of a rectangle.
#include <algorithm>

#include <tbb/blocked_range.h>

#include "sandref/core/parallel.h"
#include "sandref/passes/lighting.h"

namespace sandref {

void allocateLayerBuffers(LayerBuffers& out, int width, int height, const FrameNeeds& needs,
                          bool wantLayerPlanes, bool wantPosition, const Vec3& background,
                          bool fill) {
    out.width = width;
    out.height = height;
    const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    // resizeForOverwrite keeps an earlier frame's memory; every value is then written by the
    // fill (here, or the caller's per tile), so nothing of that frame survives.
    resizeForOverwrite(out.beauty, 4 * n);
    for (std::size_t l = 0; l < out.layer.size(); ++l) {
        Buffer<float>& plane = out.layer[l];
        if ((wantLayerPlanes && needs.layer[l]) || needs.layerPlane[l]) {
            resizeForOverwrite(plane, 3 * n);
        } else {
            plane.clear();
            plane.shrink_to_fit(); // a layer this frame does not need holds no memory
        }
    }
    if (wantPosition || needs.positionPlane) {
        resizeForOverwrite(out.position, 3 * n);
    } else {
        out.position.clear();
        out.position.shrink_to_fit();
    }
    if (fill) {
        parallelFor(tbb::blocked_range<int>(0, height, 16), [&](const tbb::blocked_range<int>& r) {
            fillLayerRect(out, Rect{0, r.begin(), width, r.end()}, background);
        });
    }
}

template <typename T>
void fillLayerRect(LayerBuffersT<T>& out, const Rect& r, const Vec3& background) noexcept {
    for (int y = r.y0; y < r.y1; ++y) {
        const std::size_t i0 = out.index(r.x0, y);
        const std::size_t i1 = i0 + static_cast<std::size_t>(r.x1 - r.x0);
        T* beauty = out.beauty.data();
        for (std::size_t i = i0; i < i1; ++i) {
            beauty[4 * i] = T(background.x);
            beauty[4 * i + 1] = T(background.y);
            beauty[4 * i + 2] = T(background.z);
            beauty[4 * i + 3] = T(0);
        }
        for (Buffer<T>& plane : out.layer) {
            if (!plane.empty()) {
                std::fill(plane.data() + 3 * i0, plane.data() + 3 * i1, T(0));
            }
        }
        if (!out.position.empty()) {
            std::fill(out.position.data() + 3 * i0, out.position.data() + 3 * i1, T(0));
        }
    }
}
template void fillLayerRect(LayerBuffersT<float>&, const Rect&, const Vec3&) noexcept;
template void fillLayerRect(LayerBuffersT<double>&, const Rect&, const Vec3&) noexcept;

} // namespace sandref

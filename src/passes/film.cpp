// The film: SampleSums filled view by view and resolved into the frame's layer buffers.
#include "film.h"

#include "sandref/core/parallel.h"

namespace sandref::detail {

template <typename T>
void addTile(const LayerBuffersT<T>& layers, const Rect& r, int width, SampleSums& sums) {
    const auto add = [&](const T* v, double* acc, std::size_t c) {
        const std::size_t len = static_cast<std::size_t>(r.x1 - r.x0) * c;
        for (int y = r.y0; y < r.y1; ++y) {
            const T* src = v + layers.index(r.x0, y) * c;
            double* dst = acc + (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                                 static_cast<std::size_t>(r.x0)) *
                                    c;
            if (sums.first) {
                for (std::size_t i = 0; i < len; ++i) {
                    dst[i] = sums.weight * static_cast<double>(src[i]);
                }
            } else {
                for (std::size_t i = 0; i < len; ++i) {
                    dst[i] += sums.weight * static_cast<double>(src[i]);
                }
            }
        }
    };
    add(layers.beauty.data(), sums.beauty.data(), 4);
    for (std::size_t l = 0; l < sums.layer.size(); ++l) {
        if (!sums.layer[l].empty()) {
            add(layers.layer[l].data(), sums.layer[l].data(), 3);
        }
    }
}
template void addTile(const LayerBuffersT<float>&, const Rect&, int, SampleSums&);
template void addTile(const LayerBuffersT<double>&, const Rect&, int, SampleSums&);

void sizeSums(SampleSums& sums, const LayerBuffers& layers) {
    resizeForOverwrite(sums.beauty, layers.beauty.size());
    for (std::size_t l = 0; l < sums.layer.size(); ++l) {
        resizeForOverwrite(sums.layer[l], layers.layer[l].size());
    }
}

void storeSums(SampleSums& sums, double wsum, LayerBuffers& layers, bool keepMeans,
               const Rect& window) {
    const auto store = [&](Buffer<double>& acc, float* v) {
        if (!window.empty()) { // only the window's values (RenderOptions::window)
            const std::size_t c = acc.size() / (static_cast<std::size_t>(layers.width) *
                                                static_cast<std::size_t>(layers.height));
            for (int y = window.y0; y < window.y1; ++y) {
                for (int x = window.x0; x < window.x1; ++x) {
                    const std::size_t p =
                        static_cast<std::size_t>(y) * static_cast<std::size_t>(layers.width) +
                        static_cast<std::size_t>(x);
                    for (std::size_t i = c * p; i < c * (p + 1); ++i) {
                        const double mean = acc[i] / wsum;
                        v[i] = static_cast<float>(mean);
                        if (keepMeans) {
                            acc[i] = mean;
                        }
                    }
                }
            }
            return;
        }
        parallelFor(tbb::blocked_range<std::size_t>(0, acc.size(), 1u << 16),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t i = r.begin(); i != r.end(); ++i) {
                            const double mean = acc[i] / wsum;
                            v[i] = static_cast<float>(mean);
                            if (keepMeans) {
                                acc[i] = mean;
                            }
                        }
                    });
    };
    store(sums.beauty, layers.beauty.data());
    for (std::size_t l = 0; l < sums.layer.size(); ++l) {
        if (!sums.layer[l].empty()) {
            store(sums.layer[l], layers.layer[l].data());
        }
    }
}

} // namespace sandref::detail

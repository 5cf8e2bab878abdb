// The exact sRGB decode table and the parallel 8-bit encoder (see post/color.h).
#include "sandref/post/color.h"
#include "sandref/core/parallel.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace sandref {

void encodeSrgb8(const float* rgb, std::size_t pixels, std::uint8_t* out) {
    const std::size_t n = pixels * 3;
    parallelFor(tbb::blocked_range<std::size_t>(0, n, 4096),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t i = r.begin(); i != r.end(); ++i) {
                              out[i] = encodeSrgb8Value(rgb[i]);
                          }
                      });
}

} // namespace sandref

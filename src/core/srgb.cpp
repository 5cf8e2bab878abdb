#include "sandref/core/srgb.h"

namespace sandref {

const std::array<float, 256>& srgb8ToLinearTable() noexcept {
    static const std::array<float, 256> kTable = [] {
        std::array<float, 256> t{};
        for (int i = 0; i < 256; ++i) {
            // Evaluated in double and rounded to float once (spec: "exact" table).
            t[static_cast<std::size_t>(i)] =
                static_cast<float>(srgbEotf(static_cast<double>(i) / 255.0));
        }
        return t;
    }();
    return kTable;
}

} // namespace sandref

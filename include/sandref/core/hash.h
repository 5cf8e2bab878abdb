// The PCG integer hash every procedural generator draws from (spec §9.0): the
// glitter, sparkle and detail maps (texture/procedural.h) and the dune height field
// (mesh/heightfield.cpp).
#pragma once

#include <cstdint>

namespace sandref {

// PCG-RXS-M-XS, 32-bit state and output.
[[nodiscard]] constexpr std::uint32_t pcgHash(std::uint32_t x) noexcept {
    const std::uint32_t s = x * 747796405u + 2891336453u;
    const std::uint32_t w = ((s >> ((s >> 28u) + 4u)) ^ s) * 277803737u;
    return (w >> 22u) ^ w;
}

} // namespace sandref

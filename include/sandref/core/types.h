// Basic value types shared by every module.
//
// Conventions (stated once, used everywhere):
//   * World space is right-handed, +Y up, metres.
//   * Colours are linear RGB floats unless a name says otherwise (e.g. `srgb8`).
//   * Image rows are stored top-down (row 0 is the top of the picture), as in EXR and PNG.
//     Screen space is y-down with pixel centres at (x + 0.5, y + 0.5).
//   * Window depth follows OpenGL: z_ndc in [-1, 1] maps to d = 0.5 * z_ndc + 0.5 in [0, 1];
//     the depth buffer is cleared to 1.0 and the test is LESS.
#pragma once

#include <cstdint>

#include <glm/glm.hpp>

namespace sandref {

template <typename T>
using Vec2T = glm::vec<2, T, glm::defaultp>;
template <typename T>
using Vec3T = glm::vec<3, T, glm::defaultp>;
template <typename T>
using Vec4T = glm::vec<4, T, glm::defaultp>;

using Vec2 = glm::vec2;
using Vec3 = glm::vec3;
using Vec4 = glm::vec4;
using DVec2 = glm::dvec2;
using DVec3 = glm::dvec3;
using DVec4 = glm::dvec4;
using Mat4 = glm::mat4;
using DMat4 = glm::dmat4;
using IVec2 = glm::ivec2;

// Integer pixel rectangle, half-open: [x0, x1) x [y0, y1).
struct Rect {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    [[nodiscard]] int width() const noexcept { return x1 - x0; }
    [[nodiscard]] int height() const noexcept { return y1 - y0; }
    [[nodiscard]] bool empty() const noexcept { return x1 <= x0 || y1 <= y0; }
};

} // namespace sandref

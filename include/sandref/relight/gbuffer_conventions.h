// The depth and normal conventions a stored G-buffer may use (docs/relight.md, "Conventions"):
// each depth convention's view depth and cleared value, the world position on a pixel's ray at
// a view depth, and the normal encodings' decoders. Shared by the import (gbuffer_import.h) and
// the geometry check (geometry_check.h), which tries the other conventions for its hint.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "sandref/core/types.h"
#include "sandref/passes/camera.h"

namespace sandref::relight {

enum class DepthConvention : std::uint8_t {
    Window,           // GL window depth d = 0.5 z_ndc + 0.5, cleared to 1
    Window01,         // D3D/Vulkan d = z_ndc in [0, 1] (standard projection), cleared to 1
    Reversed,         // reversed Z, finite far: 1 at near, 0 at far, cleared to 0
    ReversedInfinite, // reversed Z, infinite far: d = near / Z, cleared to 0
    View,             // view depth Z in metres (sandref's Z), 0 where nothing is drawn
    Ndc,              // GL z_ndc in [-1, 1], cleared to 1
};
inline constexpr std::array<DepthConvention, 6> kDepthConventions{
    DepthConvention::Window,           DepthConvention::Window01, DepthConvention::Reversed,
    DepthConvention::ReversedInfinite, DepthConvention::View,     DepthConvention::Ndc};

enum class NormalEncoding : std::uint8_t { Signed, Unorm, Octahedral, OctahedralUnorm };
inline constexpr std::array<NormalEncoding, 4> kNormalEncodings{
    NormalEncoding::Signed, NormalEncoding::Unorm, NormalEncoding::Octahedral,
    NormalEncoding::OctahedralUnorm};

// The option values (--depth, --normal-encoding) and back.
[[nodiscard]] std::string_view name(DepthConvention c) noexcept;
[[nodiscard]] std::string_view name(NormalEncoding e) noexcept;
[[nodiscard]] DepthConvention depthConvention(std::string_view name);
[[nodiscard]] NormalEncoding normalEncoding(std::string_view name);
// Every value's name, for CLI::IsMember.
[[nodiscard]] std::vector<std::string> depthConventionNames();
[[nodiscard]] std::vector<std::string> normalEncodingNames();

// Octahedral encodings store two channels (X and Y), the others three.
[[nodiscard]] constexpr bool twoChannels(NormalEncoding e) noexcept {
    return e == NormalEncoding::Octahedral || e == NormalEncoding::OctahedralUnorm;
}

// Whether a stored depth value marks a drawn pixel: anything but the convention's cleared value
// (1 for window, window01 and ndc; 0 for reversed, reversed-infinite and view), and finite.
[[nodiscard]] bool depthCovered(DepthConvention c, float d) noexcept;

// The camera's view depth Z (metres along the viewing axis) of stored depth `d` in convention c,
// in double; near and far are the scene camera's.
[[nodiscard]] double viewDepth(DepthConvention c, double d, double near, double far) noexcept;

// The world point of pixel (x, y) (top-down row) at view depth Z, in double: the pixel centre's
// NDC x and y (y from the bottom-up row, docs/relight.md), z_ndc from Z by the camera's
// projection, through the double inverse view-projection.
[[nodiscard]] DVec3 pointAtViewDepth(const CameraSetup& cam, int x, int y, double Z) noexcept;

// The view depth of world point P (distance along the viewing axis, -z_view), in double.
[[nodiscard]] double viewDepthOf(const CameraSetup& cam, const DVec3& P) noexcept;

// The normal stored as (a, b, c) in encoding e, decoded (c is unused by the octahedral ones):
// signed as is; unorm 2 v - 1 per component in float (the lighting pass normalises);
// octahedral (a, b) = (u, v) in [-1, 1], octahedral-unorm (a, b) = (u, v) * 0.5 + 0.5, decoded
// in double to a unit vector and rounded once (docs/relight.md, "Normals").
[[nodiscard]] Vec3 decodeNormal(NormalEncoding e, float a, float b, float c) noexcept;

} // namespace sandref::relight

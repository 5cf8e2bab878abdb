// Per-tile light culling: a tile's bounds and normals against each light.
#include "light_culling.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sandref/shading/diffuse.h"

namespace sandref {
namespace detail {

namespace {

bool zeroInFloat(const Vec3& CI) noexcept {
    return CI.x == 0.0f && CI.y == 0.0f && CI.z == 0.0f;
}
// The light's C I in float: the float pipeline's own; for the double pipeline the float product
// formed again, so that both pipelines take a light for zero irradiance alike (header).
const Vec3& floatCI(const FrameLight& fl) noexcept {
    return fl.CI;
}
Vec3 floatCI(const FrameLightD& fl) noexcept {
    return lightCI<float>(fl.light);
}

// Whether directional light `L` provably adds nothing to any covered pixel of `r`: every
// pixel's G-buffer normal N faces away from it by a margin (N.L < -1e-4 |N|, so the shading's
// dot of the normalised N is negative too) and, for a sand pixel, so does the contrast normal
// (N.x, ys N.y, N.z), and the material masks its lobes by N.L (maskSpecByNdotL). Then every
// diffuse model gives 0, Lambert gives 0 and the lobes are masked: the light's terms are +0
// and leave every sum's bits as they are. A missing or zero normal (shaded as +Y) never
// passes. Stops at the first pixel that does not pass.
template <typename T>
bool directionalBelowTile(const LightingFrameT<T>& lf, const GBufferViewT<T>& gb, const Rect& r,
                          const Vec3& Lf) noexcept {
    if (!GBufferViewT<T>::present(gb.normal)) {
        return false;
    }
    const bool storedMask = gb.sandMask.present();
    for (int y = r.y0; y < r.y1; ++y) {
        for (int x = r.x0; x < r.x1; ++x) {
            const std::size_t i = gb.index(x, y);
            const std::uint16_t mat = gb.material[i];
            if (mat == GBuffer::kNoMaterial) {
                continue;
            }
            const MaterialConstantsT<T>& mc = lf.materials[mat];
            const bool sand = storedMask ? gb.sandMask.at(i) >= T(0.5) : mc.sand;
            const MaterialTerms<T>& m = mc.of(sand);
            const Vec3T<T> L(Lf);
            const Vec3T<T> N{gb.normal[0].at(i), gb.normal[1].at(i), gb.normal[2].at(i)};
            const T margin = static_cast<T>(-1e-4) * std::sqrt(dot3(N, N));
            if (!(dot3(N, L) < margin)) {
                return false;
            }
            if (m.sand) {
                const T contrast = contrastDot(N, L, m.ys);
                if (!(contrast < margin) || !m.maskSpec) {
                    return false;
                }
            }
        }
    }
    return true;
}

// The world-space box that holds every covered pixel's position in `r`: from the stored positions,
// or from the depth range and the tile's corners (the frustum slice of the tile between its nearest
// and farthest depth is the hull of those eight points). False when nothing in `r` is covered.
template <typename T>
bool tileBounds(const LightingFrameT<T>& lf, const GBufferViewT<T>& gb, const Rect& r, DVec3& lo,
                DVec3& hi) noexcept {
    bool covered = false;
    lo = DVec3(std::numeric_limits<double>::infinity());
    hi = -lo;
    T dmin = T(1), dmax = T(0);
    const bool stored = gb.hasPosition();
    for (int y = r.y0; y < r.y1; ++y) {
        for (int x = r.x0; x < r.x1; ++x) {
            const std::size_t i = gb.index(x, y);
            if (gb.material[i] == GBuffer::kNoMaterial) {
                continue;
            }
            covered = true;
            if (stored) {
                const DVec3 p{gb.position[0].at(i), gb.position[1].at(i), gb.position[2].at(i)};
                lo = glm::min(lo, p);
                hi = glm::max(hi, p);
            } else {
                const T z = gb.windowDepth.at(i);
                dmin = std::min(dmin, z);
                dmax = std::max(dmax, z);
            }
        }
    }
    if (!covered) {
        return false;
    }
    if (!stored) {
        const CameraSetup& cam = lf.camera;
        const DMat4 inv = glm::inverse(cam.viewProj);
        for (const int cx : {r.x0, r.x1}) {
            for (const int cy : {r.y0, r.y1}) {
                for (const T z : {dmin, dmax}) {
                    const DVec4 ndc{2.0 * cx / cam.width - 1.0, 1.0 - 2.0 * cy / cam.height,
                                    2.0 * static_cast<double>(z) - 1.0, 1.0};
                    const DVec4 h = inv * ndc;
                    const DVec3 p = DVec3(h) / h.w;
                    lo = glm::min(lo, p);
                    hi = glm::max(hi, p);
                }
            }
        }
    }
    return std::isfinite(lo.x + lo.y + lo.z + hi.x + hi.y + hi.z);
}

} // namespace

template <typename T>
std::uint64_t cullTileLights(const LightingFrameT<T>& lf, const GBufferViewT<T>& gb, const Rect& r,
                             std::vector<FrameLightT<T>>& kept) {
    kept.clear();
    std::uint64_t culled = 0;
    DVec3 lo, hi;
    bool haveBounds = false, boundsDone = false;
    for (const FrameLightT<T>& fl : lf.lights) {
        const Light& light = fl.light;
        const bool black = zeroInFloat(floatCI(fl));
        bool cull = false;
        if (!black && light.type == LightType::Point && light.range > 0.0f) {
            if (!boundsDone) {
                haveBounds = tileBounds(lf, gb, r, lo, hi);
                boundsDone = true;
            }
            if (haveBounds) {
                const DVec3 p(light.position);
                const DVec3 q = glm::clamp(p, lo, hi);
                const double scale = std::max({glm::length(lo), glm::length(hi), 1.0});
                cull = glm::length(p - q) >
                       static_cast<double>(light.range) * (1.0 + 1e-3) + 1e-3 * scale;
            }
        } else if (!black && light.type == LightType::Directional) {
            cull = directionalBelowTile(lf, gb, r, light.direction);
        }
        if (cull) {
            ++culled;
        } else {
            kept.push_back(fl);
        }
    }
    return culled;
}
template std::uint64_t cullTileLights(const LightingFrame&, const GBufferViewT<float>&, const Rect&,
                                      std::vector<FrameLight>&);
template std::uint64_t cullTileLights(const LightingFrameD&, const GBufferViewT<double>&,
                                      const Rect&, std::vector<FrameLightD>&);

} // namespace detail

std::size_t tileLightsKept(const LightingFrame& lf, const GBufferView& gb, const Rect& r) {
    if (!lf.cullLightsPerTile || lf.lights.empty()) {
        return lf.lights.size();
    }
    std::vector<FrameLight> kept;
    return lf.lights.size() - static_cast<std::size_t>(detail::cullTileLights(lf, gb, r, kept));
}

} // namespace sandref

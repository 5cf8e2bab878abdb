// A set-up triangle's planes evaluated on Highway lanes, one pixel per lane: the screen-space
// barycentrics from the double planes (docs/rasterizer.md), rounded to T once, the perspective
// correction in T, the source-triangle weights and the window depth of the double depth plane
// (detail::depthRow, depthFromOffset), rounded to T. T is float, or double for the double
// pipeline, which keeps every value in double. Only IEEE add, subtract, multiply, divide,
// comparisons, selects and exact conversions are used, in a fixed order and never fused, so
// every target returns the same bits; raster::evalPixel is this code at one lane, and the
// resolve runs it on whole 2x2 quads (surface/surface.cpp).
//
// A per-target header: include it after <hwy/highway.h> (or foreach_target.h) inside the
// translation unit that instantiates it; its guard toggles with HWY_TARGET_TOGGLE.
#if defined(SANDREF_RASTER_PLANES_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef SANDREF_RASTER_PLANES_INL_H_
#undef SANDREF_RASTER_PLANES_INL_H_
#else
#define SANDREF_RASTER_PLANES_INL_H_
#endif

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include <hwy/highway.h>

#include "sandref/raster/raster.h"

HWY_BEFORE_NAMESPACE();
namespace sandref::raster {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// detail::depthFromOffset per lane, before the rounding to float: the window depth
// row + zdx dx of the depth plane, clamped to [0, 1] as std::clamp (NaN passes through). The
// rasterizer's tile loop and EvalPlanes both take it from here.
template <class DD, class V = hn::Vec<DD>>
HWY_INLINE V DepthFromOffset(DD dd, V row, V zdx, V dx) {
    const V d = hn::Add(row, hn::Mul(zdx, dx));
    const V zero = hn::Zero(dd), one = hn::Set(dd, 1.0);
    return hn::IfThenElse(hn::Lt(d, zero), zero, hn::IfThenElse(hn::Lt(one, d), one, d));
}

// (a0 w0 + a1 w1) + a2 w2 per lane, never fused: a value interpolated from a triangle's three
// vertices (the source weights of the set-up vertices, and the resolve's vertex attributes).
template <class V>
HWY_INLINE V WeightedSum3(V a0, V w0, V a1, V w1, V a2, V w2) {
    return hn::Add(hn::Add(hn::Mul(a0, w0), hn::Mul(a1, w1)), hn::Mul(a2, w2));
}

// The lanes' values of a plane evaluation in T (the lanes of DT).
template <class DT>
struct PlanesL {
    hn::Vec<DT> w[3]; // perspective-correct weights of the source triangle's vertices
    hn::Vec<DT> invW; // perspective-correct 1/w
    hn::Vec<DT> depth;
};

// The lane permutation type of D (what SetTableIndices returns).
template <class D>
using PermOf =
    decltype(hn::SetTableIndices(D(), static_cast<const hwy::MakeSigned<hn::TFromD<D>>*>(nullptr)));

// The entries of `field` from `first` on, each broadcast to the lanes that read it (perm, from
// EntryPerm): a load of consecutive entries, then a lane permutation.
template <class D, typename T>
HWY_INLINE hn::Vec<D> EntryOf(D d, const T* field, std::size_t first, const PermOf<D>& perm) {
    return hn::TableLookupLanes(hn::LoadU(d, field + first), perm);
}

// The permutation that gives lane j entry j / per of a load: per = 4 puts four lanes on each
// entry (the resolve's quads); per >= Lanes(d) puts every lane on the first.
template <class D>
HWY_INLINE PermOf<D> EntryPerm(D d, std::size_t per) {
    using TI = hwy::MakeSigned<hn::TFromD<D>>;
    alignas(64) TI idx[HWY_MAX_BYTES / sizeof(TI)];
    for (std::size_t j = 0; j < hn::Lanes(d); ++j) {
        idx[j] = static_cast<TI>(j / per);
    }
    return hn::SetTableIndices(d, idx);
}

// evalPixel on lanes: lane j evaluates table entry first + j / per at pixel (px, py) (the
// lanes' pixel centres, as doubles). T is float or double; DD is double lanes, DT = T lanes
// of the same count.
template <typename T, int kCap, class DD, class DT = hn::Rebind<T, DD>>
HWY_INLINE PlanesL<DT> EvalPlanes(DD dd, const PlaneTableT<T, kCap>& tab, std::size_t first,
                                  const PermOf<DD>& permD, const PermOf<DT>& permT, hn::Vec<DD> px,
                                  hn::Vec<DD> py) {
    using VD = hn::Vec<DD>;
    using VT = hn::Vec<DT>;
    static_assert(PlaneTableT<T, kCap>::kPad >= HWY_MAX_BYTES / sizeof(double));
    const DT dt;
    const auto gd = [&](const double* field) { return EntryOf(dd, field, first, permD); };
    const auto gt = [&](const T* field) { return EntryOf(dt, field, first, permT); };
    const auto toT = [&](VD x) -> VT {
        if constexpr (std::is_same_v<T, float>) {
            return hn::DemoteTo(dt, x);
        } else {
            return x;
        }
    };
    // Screen-space barycentrics l_i = (lc + la dx) + lb dy from the anchor (dx, dy exact), in
    // double, then in T; perspective correction s_i = l_i invW_i, sum = (s0 + s1) + s2. A
    // helper pixel beyond the plane's horizon (sum <= 0) keeps the screen-space values.
    const VD dx = hn::Sub(px, gd(tab.ax)), dy = hn::Sub(py, gd(tab.ay));
    VT l[3], s[3];
    for (std::size_t k = 0; k < 3; ++k) {
        l[k] = toT(hn::Add(hn::Add(gd(tab.lc[k]), hn::Mul(gd(tab.la[k]), dx)),
                           hn::Mul(gd(tab.lb[k]), dy)));
        s[k] = hn::Mul(l[k], gt(tab.invW[k]));
    }
    PlanesL<DT> r;
    r.invW = hn::Add(hn::Add(s[0], s[1]), s[2]);
    const auto persp = hn::Gt(r.invW, hn::Zero(dt));
    VT b[3];
    for (std::size_t k = 0; k < 3; ++k) {
        b[k] = hn::IfThenElse(persp, hn::Div(s[k], r.invW), l[k]);
    }
    // weights = (sw0 b0 + sw1 b1) + sw2 b2 per component.
    for (std::size_t c = 0; c < 3; ++c) {
        r.w[c] =
            WeightedSum3(gt(tab.sw[0][c]), b[0], gt(tab.sw[1][c]), b[1], gt(tab.sw[2][c]), b[2]);
    }
    // The depth plane as detail::depthRow and depthFromOffset: row = z0 + zdy (py - y0),
    // depth = clamp(row + zdx (px - x0), 0, 1), rounded to T.
    const VD row = hn::Add(gd(tab.z0), hn::Mul(gd(tab.zdy), hn::Sub(py, gd(tab.y0))));
    r.depth = toT(DepthFromOffset(dd, row, gd(tab.zdx), hn::Sub(px, gd(tab.x0))));
    return r;
}

} // namespace HWY_NAMESPACE
} // namespace sandref::raster
HWY_AFTER_NAMESPACE();

#endif

// The sampler's filtering of many lookups of one texture (raster spec §4.8-§4.11): lookups
// grouped by their first mip level, the same probe of every lookup of a group filtered
// together on the lanes of a vector, each lookup's probes summed one after another in probe
// order, so every target, SCALAR included, and any batch size return the same bits. The texel
// format, colour space and channel count are template parameters, so the inner loops carry no
// per-texel switch; FilteredFormat<F> is what each per-format kernel file compiles
// (src/texture/sampler_<format>.cpp, one translation unit per format so that they compile in
// parallel).
//
// A per-target header: include it after <hwy/highway.h> (or foreach_target.h) inside the
// translation unit that instantiates it; its guard toggles with HWY_TARGET_TOGGLE.
#if defined(SANDREF_TEXTURE_SAMPLER_FILTER_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef SANDREF_TEXTURE_SAMPLER_FILTER_INL_H_
#undef SANDREF_TEXTURE_SAMPLER_FILTER_INL_H_
#else
#define SANDREF_TEXTURE_SAMPLER_FILTER_INL_H_
#endif

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include <hwy/highway.h>

#include "sampler_common.h"
#include "sampler_lanes-inl.h"
#include "sandref/texture/params.h"
#include "sandref/texture/sampler.h"
#include "sandref/texture/texture.h"

HWY_BEFORE_NAMESPACE();
namespace sandref {
namespace HWY_NAMESPACE {
namespace {
namespace hn = hwy::HWY_NAMESPACE;

constexpr std::size_t kChunk = 64; // lookups grouped per pass; a multiple of every lane count

// The level choice of lookups: first level, blend weight to the next, probe count and the
// major axis the probes step along, one array per value.
template <typename T>
struct Picks {
    alignas(64) std::int32_t level[kChunk];
    alignas(64) T frac[kChunk], probes[kChunk], mu[kChunk], mv[kChunk];
};

// Level choice of lookups first..first + Lanes(d) (raster spec §4.8-§4.10).
template <class D, typename T = hn::TFromD<D>>
HWY_INLINE void PickLevels(D d, const Texture& tex, const SamplerDesc& s, const T* dxu,
                           const T* dxv, const T* dyu, const T* dyv, std::size_t k, Picks<T>& p) {
    const IdxD<D> di;
    // Bilinear needs no case of its own: ComputeLod gives it lambda 0 and one probe.
    const LodL<D> lod = ComputeLod(d, tex, s, hn::Load(d, dxu + k), hn::Load(d, dxv + k),
                                   hn::Load(d, dyu + k), hn::Load(d, dyv + k));
    const auto last = hn::Set(di, static_cast<int>(tex.levels.size()) - 1);
    const auto l0 = Truncate(d, lod.lambda); // lambda >= 0: truncation is floor
    hn::Vec<D> frac = Quantise(d, hn::Sub(lod.lambda, ToReal(d, l0)), s.mipFractionBits);
    // lambda clamped to levels - 1: the smallest level alone
    if constexpr (sizeof(T) == 4) {
        const auto atLast = hn::RebindMask(d, hn::Not(hn::Gt(last, l0))); // l0 >= last
        frac = hn::IfThenZeroElse(atLast, frac);
    } else {
        frac = hn::IfThenZeroElse(hn::Ge(ToReal(d, l0), ToReal(d, last)), frac);
    }
    hn::Store(hn::Min(l0, last), di, p.level + k);
    hn::Store(frac, d, p.frac + k);
    hn::Store(lod.probes, d, p.probes + k);
    hn::Store(lod.majorU, d, p.mu + k);
    hn::Store(lod.majorV, d, p.mv + k);
}

// The lookups of a chunk as columns, one array per value (uv and its derivatives), with the
// caller's scale applied and padded with zero footprints at the origin up to kChunk.
template <typename T>
struct ChunkIn {
    alignas(64) T u[kChunk], v[kChunk], dxu[kChunk], dxv[kChunk], dyu[kChunk], dyv[kChunk];
};

// The lookups of one group (one first level), one array per value, padded with harmless
// lookups (one probe at the origin) up to a whole number of vectors. A group that holds its
// whole chunk (the common case) points at the chunk's and the picks' arrays, whose padding
// lanes are such lookups already; any other group copies its lookups into `own`.
template <typename T>
struct Group {
    std::uint32_t count = 0;
    bool whole = false; // lookup j of the group is lookup j of the chunk
    const T *u = nullptr, *v = nullptr, *mu = nullptr, *mv = nullptr, *frac = nullptr, *n = nullptr;
    alignas(64) std::uint32_t index[kChunk];
    struct Own {
        alignas(64) T u[kChunk], v[kChunk], mu[kChunk], mv[kChunk], frac[kChunk], n[kChunk];
    } own;
    void read(const T* u_, const T* v_, const T* mu_, const T* mv_, const T* frac_,
              const T* n_) noexcept {
        u = u_;
        v = v_;
        mu = mu_;
        mv = mv_;
        frac = frac_;
        n = n_;
    }
};

// One group on vectors of d: probe i = 1..N of every lane together (a lane with N <= 1 takes
// one probe at uv itself), each probe trilinear between the group's two levels where the lane
// blends, summed in probe order and divided by N; channel c of lookup k to out[c][k] where
// out[c] is not null.
template <TexelFormat F, bool Srgb, int kCh, class D, typename T = hn::TFromD<D>>
HWY_INLINE void FilterGroup(D d, const Texture& tex, const SamplerDesc& s, int level, Group<T>& g,
                            T* const* out) {
    using V = hn::Vec<D>;
    const std::size_t N = hn::Lanes(d);
    const std::size_t end = (g.count + N - 1) / N * N;
    if (!g.whole) {
        for (std::size_t k = g.count; k < end; ++k) { // padding: one probe at the origin
            g.index[k] = 0;
            g.own.u[k] = g.own.v[k] = g.own.mu[k] = g.own.mv[k] = g.own.frac[k] = T(0);
            g.own.n[k] = T(1);
        }
    }
    const int last = static_cast<int>(tex.levels.size()) - 1;
    const detail::LevelRef L0 = detail::levelRef(tex.levels[static_cast<std::size_t>(level)]);
    const detail::LevelRef L1 =
        detail::levelRef(tex.levels[static_cast<std::size_t>(std::min(level + 1, last))]);
    const V one = hn::Set(d, 1.0f), half = hn::Set(d, 0.5f);
    const V w0 = hn::Set(d, static_cast<T>(tex.levels[0].width));
    const V h0 = hn::Set(d, static_cast<T>(tex.levels[0].height));
    const V limit = hn::Set(d, static_cast<T>(kInRangeLimit / 2.0f));
    for (std::size_t i0 = 0; i0 < end; i0 += N) {
        const V u = hn::Load(d, g.u + i0), v = hn::Load(d, g.v + i0);
        const V mu = hn::Load(d, g.mu + i0), mv = hn::Load(d, g.mv + i0);
        const V f = hn::Load(d, g.frac + i0), n = hn::Load(d, g.n + i0);
        const V f1 = hn::Sub(one, f);
        const auto blend = hn::Gt(f, hn::Zero(d));
        const bool anyBlend = !hn::AllFalse(d, blend);
        const auto single = hn::Le(n, one);
        const V np1 = hn::Add(n, one); // n + 1, exact
        const int probes = static_cast<int>(hn::GetLane(hn::MaxOfLanes(d, n)));
        V sum[4], first[4];
        for (int c = 0; c < kCh; ++c) {
            sum[c] = hn::Zero(d);
            first[c] = hn::Zero(d);
        }
        const auto probeLoop = [&](auto inRange) {
            constexpr bool kInRange = decltype(inRange)::value;
            for (int i = 1; i <= probes; ++i) {
                // EXT_texture_filter_anisotropic example: probe i at uv + (i / (N + 1) - 1/2)
                // major.
                const V fi = hn::Set(d, static_cast<T>(i));
                const V t = hn::Sub(hn::Div(fi, np1), half);
                const V pu = hn::IfThenElse(single, u, hn::Add(u, hn::Mul(t, mu)));
                const V pv = hn::IfThenElse(single, v, hn::Add(v, hn::Mul(t, mv)));
                V c0[4];
                Bilinear<F, Srgb, kCh, kInRange>(d, L0, s, pu, pv, c0);
                if (anyBlend) {
                    V c1[4];
                    Bilinear<F, Srgb, kCh, kInRange>(d, L1, s, pu, pv, c1);
                    for (int c = 0; c < kCh; ++c) {
                        c0[c] = hn::IfThenElse(
                            blend, hn::Add(hn::Mul(c0[c], f1), hn::Mul(c1[c], f)), c0[c]);
                    }
                }
                const auto active = hn::Le(fi, n);
                for (int c = 0; c < kCh; ++c) {
                    sum[c] = hn::IfThenElse(active, hn::Add(sum[c], c0[c]), sum[c]);
                    if (i == 1) {
                        first[c] = c0[c];
                    }
                }
            }
        };
        // Every probe lies within |u| + |mu| / 2 of the lookup (|t| < 1/2), and no level is
        // wider than level 0: below 2^21 texels at level 0 (NaN and Inf fail the test) every
        // texel coordinate of every probe, x = p W - 1/2, is finite and within FloorToInt's
        // +-2^22.
        const auto near = hn::And(hn::Lt(hn::Mul(hn::Add(hn::Abs(u), hn::Abs(mu)), w0), limit),
                                  hn::Lt(hn::Mul(hn::Add(hn::Abs(v), hn::Abs(mv)), h0), limit));
        if (hn::AllTrue(d, near)) {
            probeLoop(std::true_type{});
        } else {
            probeLoop(std::false_type{});
        }
        V res[4];
        for (int c = 0; c < kCh; ++c) {
            res[c] = hn::IfThenElse(single, first[c], hn::Div(sum[c], n));
        }
        if (g.whole && i0 + N <= g.count) { // whole vectors of a whole chunk: column stores
            for (int c = 0; c < kCh; ++c) {
                if (out[c] != nullptr) {
                    hn::StoreU(res[c], d, out[c] + i0);
                }
            }
            continue;
        }
        alignas(64) T lanes[HWY_MAX_BYTES / sizeof(T)];
        for (int c = 0; c < kCh; ++c) {
            if (out[c] == nullptr) {
                continue;
            }
            hn::Store(res[c], d, lanes);
            for (std::size_t k = 0; k < N && i0 + k < g.count; ++k) {
                out[c][g.whole ? i0 + k : g.index[i0 + k]] = lanes[k];
            }
        }
    }
}

// The `count` (<= kChunk) lookups of `in`: level choice per lookup, then one FilterGroup per
// first level.
template <TexelFormat F, bool Srgb, int kCh, typename T>
void FilterChunk(const Texture& tex, const SamplerDesc& s, std::size_t count, const ChunkIn<T>& in,
                 T* const* out) {
    constexpr int kMaxLevels = 32;
    const hn::ScalableTag<T> d;
    Picks<T> picks;
    const auto pick = [&](auto tag) {
        const std::size_t N = hn::Lanes(tag);
        for (std::size_t k = 0; k < count; k += N) {
            PickLevels(tag, tex, s, in.dxu, in.dxv, in.dyu, in.dyv, k, picks);
        }
    };
    if (count <= 4) {
        pick(hn::CappedTag<T, 4>());
    } else {
        pick(d);
    }
    // Most chunks have one first level. Testing for that first keeps the histogram's
    // increments of one counter (a chain of store-to-load forwards) off the common path.
    std::uint32_t perLevel[kMaxLevels] = {};
    const std::int32_t level0 = picks.level[0];
    bool oneLevel = true;
    for (std::size_t k = 1; k < count; ++k) {
        oneLevel = oneLevel && picks.level[k] == level0;
    }
    if (oneLevel) {
        perLevel[level0] = static_cast<std::uint32_t>(count);
    } else {
        for (std::size_t k = 0; k < count; ++k) {
            ++perLevel[picks.level[k]];
        }
    }
    // A few lookups (a single sample() call) take 4-lane vectors, so that one lookup does
    // not pay for 16 lanes of gathers.
    const auto filter = [&](int level, Group<T>& g) {
        if (g.count <= 4) {
            FilterGroup<F, Srgb, kCh>(hn::CappedTag<T, 4>(), tex, s, level, g, out);
        } else {
            FilterGroup<F, Srgb, kCh>(d, tex, s, level, g, out);
        }
    };
    Group<T> g;
    for (int level = 0; level < kMaxLevels; ++level) {
        if (perLevel[level] == 0) {
            continue;
        }
        g.count = perLevel[level];
        g.whole = g.count == count;
        if (g.whole) {
            g.read(in.u, in.v, picks.mu, picks.mv, picks.frac, picks.probes);
            filter(level, g);
            return;
        }
        std::uint32_t j = 0;
        for (std::size_t k = 0; k < count; ++k) {
            if (picks.level[k] != level) {
                continue;
            }
            g.index[j] = static_cast<std::uint32_t>(k);
            g.own.u[j] = in.u[k];
            g.own.v[j] = in.v[k];
            g.own.mu[j] = picks.mu[k];
            g.own.mv[j] = picks.mv[k];
            g.own.frac[j] = picks.frac[k];
            g.own.n[j] = picks.probes[k];
            ++j;
        }
        g.read(g.own.u, g.own.v, g.own.mu, g.own.mv, g.own.frac, g.own.n);
        filter(level, g);
    }
}

// A chunk's input from columns: value times scale (skipped for 1, so that the values pass
// unchanged), zero past count up to kChunk.
template <typename T>
HWY_INLINE void ChunkFromColumns(const LookupColumnsT<T>& c, std::size_t first, std::size_t count,
                                 ChunkIn<T>& in) {
    const hn::ScalableTag<T> d;
    const std::size_t N = hn::Lanes(d);
    const bool scaled = c.scale != T(1);
    const auto copy = [&](const T* src, T* dst) {
        src += first;
        std::size_t k = 0;
        const auto m = hn::Set(d, c.scale);
        for (; k + N <= count; k += N) {
            const auto x = hn::LoadU(d, src + k);
            hn::Store(scaled ? hn::Mul(x, m) : x, d, dst + k);
        }
        for (; k < count; ++k) {
            dst[k] = scaled ? src[k] * c.scale : src[k];
        }
        for (; k < kChunk; ++k) {
            dst[k] = T(0);
        }
    };
    copy(c.u, in.u);
    copy(c.v, in.v);
    copy(c.dudx, in.dxu);
    copy(c.dvdx, in.dxv);
    copy(c.dudy, in.dyu);
    copy(c.dvdy, in.dyv);
}

template <TexelFormat F, bool Srgb, int kCh, typename T>
void FilteredColumns(const Texture& tex, const SamplerDesc& s, std::size_t n,
                     const LookupColumnsT<T>& c, T* const* out) {
    ChunkIn<T> in;
    for (std::size_t first = 0; first < n; first += kChunk) {
        const std::size_t count = std::min(kChunk, n - first);
        ChunkFromColumns(c, first, count, in);
        T* const at[4] = {out[0] ? out[0] + first : nullptr, out[1] ? out[1] + first : nullptr,
                          out[2] ? out[2] + first : nullptr,
                          kCh == 4 && out[3] ? out[3] + first : nullptr};
        FilterChunk<F, Srgb, kCh>(tex, s, count, in, at);
    }
}

template <TexelFormat F, bool Srgb, typename T>
void FilteredChannels(const Texture& tex, const SamplerDesc& s, std::size_t n,
                      const LookupColumnsT<T>& c, T* const* out, int channels) {
    if (channels == 3) {
        FilteredColumns<F, Srgb, 3>(tex, s, n, c, out);
    } else {
        FilteredColumns<F, Srgb, 4>(tex, s, n, c, out);
    }
}

// Bilinear and Trilinear lookups of a texture of format F with at least one non-empty level;
// channels 3 leaves the fourth channel unfiltered (out[3] untouched), any other value filters
// all four. Only the 8-bit formats have an sRGB variant.
template <TexelFormat F, typename T>
void FilteredFormat(const Texture& tex, const SamplerDesc& s, std::size_t n,
                    const LookupColumnsT<T>& c, T* const* out, int channels) {
    if constexpr (F == TexelFormat::R8 || F == TexelFormat::RGBA8) {
        if (tex.colorSpace == ColorSpace::SRGB) {
            FilteredChannels<F, true>(tex, s, n, c, out, channels);
            return;
        }
    }
    FilteredChannels<F, false>(tex, s, n, c, out, channels);
}

} // namespace
} // namespace HWY_NAMESPACE
} // namespace sandref
HWY_AFTER_NAMESPACE();

#endif // include guard

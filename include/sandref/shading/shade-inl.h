// The shading terms and the final combination of spec §2, written once on Highway lanes
// (docs/shading.md, "Lanes"): every term takes vectors of pixels and returns vectors, with
// masks and selects where the formula has a case, never a data-dependent branch. The lighting
// pass runs it on full vectors of pixels of one material, compiled for every SIMD target;
// shadePixel (float and double) and `sandref probe` run the same functions at one lane.
//
// Every operation is the IEEE operation of the formula in its written order: Mul then Add (no
// MulAdd, which is fused on AVX2 and later), exact Div and Sqrt, selects where the scalar form
// has `?:`. Lanes a case does not take may compute NaN or infinity; the select discards them.
// Branches remain only on values that are the same for every lane (a material's switches, a
// light's type, "no lane needs this").
//
// The code is split by layer, each file opening with its declaration list:
//   core/vec3-inl.h         the 3-vector algebra, sat, safeNormalize, one-lane helpers
//   shading/pow-inl.h       exp2, log2, powSafe
//   shading/diffuse-inl.h   layer 1, the diffuse models (spec §4)
//   shading/lobes-inl.h     layers 2, 4 and 5, the specular lobes and H, R (spec §5, §7, §10)
//   shading/rim-inl.h       layer 3, the rim (spec §6)
//   shading/combine-inl.h   the combination (spec §2) and the probe's trace
// This header includes them all.
//
// A per-target header: include it after <hwy/highway.h> (or foreach_target.h) inside the
// translation unit that instantiates it; its guard toggles with HWY_TARGET_TOGGLE.
#if defined(SANDREF_SHADING_SHADE_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef SANDREF_SHADING_SHADE_INL_H_
#undef SANDREF_SHADING_SHADE_INL_H_
#else
#define SANDREF_SHADING_SHADE_INL_H_
#endif

#include <hwy/highway.h>

#include "sandref/core/vec3-inl.h"
#include "sandref/shading/combine-inl.h"
#include "sandref/shading/diffuse-inl.h"
#include "sandref/shading/lobes-inl.h"
#include "sandref/shading/pow-inl.h"
#include "sandref/shading/rim-inl.h"

#endif // include guard

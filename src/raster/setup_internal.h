// What the rasterizer's setup shares between its files: the per-vertex records the vertex stage
// on lanes computes (setup.cpp) and the clipper and triangle setup read (setup_clip.cpp).
#pragma once

#include <cstdint>
#include <vector>

#include "raster_internal.h"

namespace sandref::raster::detail {

struct GuardScale {
    double gx, gy; // guard-band planes are x = +-gx * w, y = +-gy * w
};

struct Viewport {
    double width, height;
    double limit; // accepted |window coordinate| beyond the viewport, in pixels
};

// A polygon vertex after the divide and the snap.
struct ScreenVertex {
    std::int32_t x = 0, y = 0;
    float fx = 0.0f, fy = 0.0f; // unsnapped window position, rounded to float (pixels)
    float z = 0.0f, invW = 0.0f;
    bool valid = false; // false for w <= 0 (a vertex at the clip-space origin)
};

// Per-vertex work shared by every triangle that uses the vertex (a post-transform cache):
// computed once per vertex with the same arithmetic the clipper applies to the vertices of a
// clipped polygon (project), so a triangle gets bit-identical values whichever path it takes.
struct VertexInfo {
    ScreenVertex screen;
    unsigned view = 0;      // view-volume outcode bits (trivial reject)
    bool needsClip = false; // outside near/far or a guard-band plane
    bool finite = true;
};

// A vertex's view outcode and finiteness in one word, for the triage of triangles on lanes.
constexpr std::uint32_t kCodeView = 0x3Fu;      // the six view-volume outcode bits
constexpr std::uint32_t kCodeNonFinite = 0x80u; // a coordinate is NaN or infinite
[[nodiscard]] inline std::uint32_t vertexCode(const VertexInfo& v) noexcept {
    return v.view | (v.finite ? 0u : kCodeNonFinite);
}

// Verdicts of the triage (TriageTriangles).
constexpr std::uint32_t kSetUp = 0, kDropped = 1, kOutside = 2;

// The triangles and counters of one chunk of source triangles.
struct ChunkOutput {
    std::vector<SetupTriangle> tris;
    SetupCounters counters;
};

// Sets up source triangle `tri` (its vertices' records in `verts`): the triangle itself or, when
// a vertex needs clipping, the fan of its clipped polygon, appended to out.tris; a triangle that
// is rejected is counted in out.counters instead (setup_clip.cpp).
void setupOne(const DrawInput& in, const Buffer<VertexInfo>& verts, std::uint32_t tri,
              CullMode cull, const GuardScale& g, const Viewport& vp, ChunkOutput& out);

} // namespace sandref::raster::detail

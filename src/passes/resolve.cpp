// The G-buffer resolve of one tile (passes/frame.h), pixel by pixel through surface/surface.h.
#include "sandref/passes/frame.h"
#include "sandref/surface/surface.h"

namespace sandref {

void resolveTile(const ResolveContext& ctx, const Rect& rect, GBuffer& gb) {
    const raster::VisBuffer& vis = ctx.raster->vis;
    const bool coarse = ctx.derivatives == Derivatives::Coarse;
    // Walk 2x2 quads (tiles start on even pixels); with coarse derivatives all pixels of a
    // quad covered by one triangle share one pair of differences, computed once.
    for (int qy = rect.y0 & ~1; qy < rect.y1; qy += 2) {
        for (int qx = rect.x0 & ~1; qx < rect.x1; qx += 2) {
            std::uint32_t cachedTri = raster::kNoTriangle;
            QuadDerivatives cached;
            for (int k = 0; k < 4; ++k) {
                const int x = qx + (k & 1), y = qy + (k >> 1);
                if (x < rect.x0 || x >= rect.x1 || y < rect.y0 || y >= rect.y1) {
                    continue;
                }
                const std::uint32_t tri =
                    vis.triangle[static_cast<std::size_t>(y) * static_cast<std::size_t>(vis.width) +
                                 static_cast<std::size_t>(x)];
                if (tri == raster::kNoTriangle) {
                    continue;
                }
                if (!coarse || tri != cachedTri) {
                    // Derivatives feed texture lookups and the derivative planes only: a
                    // material without textures in a frame that stores no derivatives skips
                    // the helper-pixel evaluations.
                    cached = needsDerivatives(ctx, tri, gb) ? quadDerivatives(ctx, tri, x, y)
                                                            : QuadDerivatives{};
                    cachedTri = coarse ? tri : raster::kNoTriangle;
                }
                storePixel(gb, x, y, resolvePixel(ctx, tri, x, y, cached, nullptr));
            }
        }
    }
}

} // namespace sandref

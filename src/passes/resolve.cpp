// The G-buffer resolve of one tile (passes/frame.h), through surface/surface.h.
#include "sandref/passes/frame.h"
#include "sandref/surface/surface.h"

namespace sandref {

void resolveTile(const ResolveContext& ctx, const Rect& rect, GBuffer& gb) {
    resolveRect(ctx, rect, gb);
}

} // namespace sandref

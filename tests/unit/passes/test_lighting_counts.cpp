// The tile kernel's named counts (detail::TileCounts) and how a tile's LightingCounts are made
// from them: each field lands in its own field, a culled light's pairs count as skipped, and a
// tile without coverage counts nothing.
#include <catch2/catch.hpp>

#include "sandref/passes/detail/lighting_internal.h"

using namespace sandref;

TEST_CASE("tileLightingCounts: every kernel count in its own field, culled pairs skipped",
          "[lighting][counts]") {
    detail::TileCounts c;
    c.shaded = 10;
    c.evaluations = 20;
    c.skipped = 3;
    c.badNormals = 1;
    c.sand = 4;
    const LightingCounts t = detail::tileLightingCounts(c, 2);
    CHECK(t.shaded == 10u);
    CHECK(t.evaluations == 20u);
    CHECK(t.skipped == 3u + 2u * 10u); // 2 culled lights for each of the 10 pixels
    CHECK(t.badNormals == 1u);
    CHECK(t.tiles == 1u);
    CHECK(t.tileLightsCulled == 2u);
    CHECK(t.sand == 4u);
    RenderStats st;
    storeLightingCounts(t, st);
    CHECK(st.pixelsShaded == 10u);
    CHECK(st.lightEvaluations == 20u);
    CHECK(st.lightsSkipped == 23u);
    CHECK(st.badNormals == 1u);
    CHECK(st.tilesShaded == 1u);
    CHECK(st.tileLightsCulled == 2u);
    CHECK(st.sandPixelsShaded == 4u);
}

TEST_CASE("tileLightingCounts: a tile that shaded nothing is not counted", "[lighting][counts]") {
    detail::TileCounts c;
    c.skipped = 5; // not reachable from the kernel, and still not counted
    const LightingCounts t = detail::tileLightingCounts(c, 3);
    CHECK(t.shaded == 0u);
    CHECK(t.skipped == 0u);
    CHECK(t.tiles == 0u);
    CHECK(t.tileLightsCulled == 0u);
}

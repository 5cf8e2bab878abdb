// TileGrid: tile counts, rectangles and row-major indices, including the cut last column/row.
#include <atomic>
#include <cstdint>
#include <vector>

#include <catch2/catch.hpp>

#include "sandref/core/tiles.h"

using namespace sandref;

namespace {

bool sameRect(const Rect& a, const Rect& b) {
    return a.x0 == b.x0 && a.y0 == b.y0 && a.x1 == b.x1 && a.y1 == b.y1;
}

// Every pixel of the image lies in exactly one tile rectangle, and that tile is indexAt's.
void checkCoversOnce(const TileGrid& g) {
    std::vector<int> owner(static_cast<std::size_t>(g.width) * static_cast<std::size_t>(g.height),
                           -1);
    for (int i = 0; i < g.count(); ++i) {
        const Rect r = g.rect(i);
        REQUIRE_FALSE(r.empty());
        CHECK(r.width() <= g.tileSize);
        CHECK(r.height() <= g.tileSize);
        CHECK(g.indexAt(r.x0, r.y0) == i);
        for (int y = r.y0; y < r.y1; ++y) {
            for (int x = r.x0; x < r.x1; ++x) {
                int& o = owner[static_cast<std::size_t>(y) * static_cast<std::size_t>(g.width) +
                               static_cast<std::size_t>(x)];
                CHECK(o == -1);
                o = i;
                CHECK(g.indexAt(x, y) == i);
            }
        }
    }
    for (const int o : owner) {
        CHECK(o >= 0);
    }
}

} // namespace

TEST_CASE("TileGrid: width and height not multiples of the tile", "[core][tiles]") {
    const TileGrid g(100, 33, 16);
    CHECK(g.tilesX == 7); // 6 full tiles and one of 4 pixels
    CHECK(g.tilesY == 3); // 2 full rows and one of 1 pixel
    CHECK(g.count() == 21);
    CHECK(sameRect(g.rect(0), Rect{0, 0, 16, 16}));
    CHECK(sameRect(g.rect(6), Rect{96, 0, 100, 16}));   // last column, cut to 4 pixels
    CHECK(sameRect(g.rect(7), Rect{0, 16, 16, 32}));    // row-major: next row starts at 7
    CHECK(sameRect(g.rect(20), Rect{96, 32, 100, 33})); // the 4x1 corner
    CHECK(sameRect(g.rect(6, 2), g.rect(20)));
    CHECK(g.index(6, 2) == 20);
    CHECK(g.index(0, 1) == 7);
    CHECK(g.column(95) == 5);
    CHECK(g.column(96) == 6);
    CHECK(g.row(31) == 1);
    CHECK(g.row(32) == 2);
    checkCoversOnce(g);
}

TEST_CASE("TileGrid: exact multiples leave no partial tiles", "[core][tiles]") {
    const TileGrid g(64, 32, 16);
    CHECK(g.tilesX == 4);
    CHECK(g.tilesY == 2);
    CHECK(sameRect(g.rect(7), Rect{48, 16, 64, 32}));
    checkCoversOnce(g);
}

TEST_CASE("TileGrid: a 1x1 image is one 1x1 tile", "[core][tiles]") {
    const TileGrid g(1, 1, 8);
    CHECK(g.tilesX == 1);
    CHECK(g.tilesY == 1);
    CHECK(g.count() == 1);
    CHECK(sameRect(g.rect(0), Rect{0, 0, 1, 1}));
    CHECK(g.indexAt(0, 0) == 0);
    checkCoversOnce(g);
}

TEST_CASE("TileGrid: a tile larger than the image is the whole image", "[core][tiles]") {
    const TileGrid g(33, 17, 256);
    CHECK(g.count() == 1);
    CHECK(sameRect(g.rect(0), Rect{0, 0, 33, 17}));
    checkCoversOnce(g);
    // One pixel more than a tile in one direction only: two tiles, the second one pixel wide.
    const TileGrid h(257, 10, 256);
    CHECK(h.tilesX == 2);
    CHECK(h.tilesY == 1);
    CHECK(sameRect(h.rect(1), Rect{256, 0, 257, 10}));
    checkCoversOnce(h);
}

TEST_CASE("TileGrid: parallelForEach visits every tile once with its rectangle", "[core][tiles]") {
    const TileGrid g(70, 45, 8);
    std::vector<std::atomic<int>> visits(static_cast<std::size_t>(g.count()));
    std::atomic<bool> rectsMatch{true};
    g.parallelForEach([&](int i, const Rect& r) {
        ++visits[static_cast<std::size_t>(i)];
        if (!sameRect(r, g.rect(i))) {
            rectsMatch = false;
        }
    });
    CHECK(rectsMatch.load());
    for (const auto& v : visits) {
        CHECK(v.load() == 1);
    }
}

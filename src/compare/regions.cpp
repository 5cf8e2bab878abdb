// Connected regions of failing pixels (compare.h, findRegions; docs/compare.md, "Regions and worst
// pixels").
#include <algorithm>
#include <cstdint>
#include <numeric>

#include "sandref/compare/compare.h"

namespace sandref::compare {

namespace {

// Union-find over provisional labels, with path halving; the smaller label becomes the root,
// so a region's root is the label of its first pixel in row order.
int findRoot(std::vector<int>& parent, int a) {
    while (parent[static_cast<std::size_t>(a)] != a) {
        const auto i = static_cast<std::size_t>(a);
        parent[i] = parent[static_cast<std::size_t>(parent[i])];
        a = parent[i];
    }
    return a;
}

void unite(std::vector<int>& parent, int a, int b) {
    a = findRoot(parent, a);
    b = findRoot(parent, b);
    if (a != b) {
        parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
    }
}

} // namespace

RegionSummary findRegions(const std::vector<std::uint8_t>& fail, int width, int height,
                          const std::vector<float>& error, std::size_t top) {
    RegionSummary out;
    const auto W = static_cast<std::size_t>(width);
    const std::size_t n = W * static_cast<std::size_t>(height);
    std::vector<int> label(n, -1);
    std::vector<int> parent;
    // Pass 1: a failing pixel joins the labels of its failing neighbours already scanned (west,
    // north-west, north, north-east); the others of the 8 see it from their side.
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            const std::size_t p = static_cast<std::size_t>(y) * W + static_cast<std::size_t>(x);
            if (fail[p] == 0) {
                continue;
            }
            int l = -1;
            const int nb[4][2] = {{-1, 0}, {-1, -1}, {0, -1}, {1, -1}};
            for (const auto& d : nb) {
                const int xx = x + d[0], yy = y + d[1];
                if (xx < 0 || yy < 0 || xx >= width) {
                    continue;
                }
                const int q =
                    label[static_cast<std::size_t>(yy) * W + static_cast<std::size_t>(xx)];
                if (q < 0) {
                    continue;
                }
                if (l < 0) {
                    l = q;
                } else {
                    unite(parent, l, q);
                }
            }
            if (l < 0) {
                l = static_cast<int>(parent.size());
                parent.push_back(l);
            }
            label[p] = l;
        }
    }
    // Pass 2: per root, in the row order of the regions' first pixels.
    std::vector<int> index(parent.size(), -1); // root -> region
    std::vector<Region> regions;
    std::vector<std::vector<std::pair<double, std::size_t>>> members; // (|d|, pixel) per region
    for (std::size_t p = 0; p < n; ++p) {
        if (label[p] < 0) {
            continue;
        }
        const int root = findRoot(parent, label[p]);
        int& r = index[static_cast<std::size_t>(root)];
        const int x = static_cast<int>(p % W), y = static_cast<int>(p / W);
        const double e = static_cast<double>(error[p]);
        if (r < 0) {
            r = static_cast<int>(regions.size());
            Region g;
            g.x0 = g.x1 = x;
            g.y0 = g.y1 = y;
            g.worst.x = x;
            g.worst.y = y;
            g.worst.error = e;
            regions.push_back(g);
            members.emplace_back();
        }
        members[static_cast<std::size_t>(r)].emplace_back(e, p);
        Region& g = regions[static_cast<std::size_t>(r)];
        ++g.pixels;
        g.x0 = std::min(g.x0, x);
        g.x1 = std::max(g.x1, x);
        g.y1 = y;
        if (e > g.worst.error) {
            g.worst.x = x;
            g.worst.y = y;
            g.worst.error = e;
        }
        ++out.failingPixels;
    }
    out.regions = regions.size();
    for (const Region& g : regions) {
        out.isolated += g.pixels == 1 ? 1u : 0u;
        out.inAreas += g.pixels >= 2 ? g.pixels : 0u;
        out.largest = std::max(out.largest, g.pixels);
    }
    std::vector<std::size_t> order(regions.size());
    std::iota(order.begin(), order.end(), std::size_t(0));
    const std::size_t k = std::min(top, order.size());
    std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(k), order.end(),
                      [&](std::size_t a, std::size_t b) {
                          return regions[a].pixels != regions[b].pixels
                                     ? regions[a].pixels > regions[b].pixels
                                     : a < b;
                      });
    for (std::size_t i = 0; i < k; ++i) {
        Region g = regions[order[i]];
        // The lower median of (|d|, pixel): ties in |d| resolve in row order.
        auto& m = members[order[i]];
        const auto mid = m.begin() + static_cast<std::ptrdiff_t>((m.size() - 1) / 2);
        std::nth_element(m.begin(), mid, m.end());
        g.typical.x = static_cast<int>(mid->second % W);
        g.typical.y = static_cast<int>(mid->second / W);
        g.typical.error = mid->first;
        out.top.push_back(std::move(g));
    }
    return out;
}

} // namespace sandref::compare

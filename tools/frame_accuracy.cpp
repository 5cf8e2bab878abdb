// Prints the whole-frame float-against-double table of docs/accuracy.md: each scene rendered
// at one sample per pixel with render.precision = "float" and "double" (in memory, same
// settings otherwise), and per output plane the largest, 99.9th-percentile and mean absolute
// difference over covered pixels' values, the mean relative one where the double value exceeds
// 1e-3, and the share of values that differ at all.
// Usage: build/release/frame_accuracy [--width W --height H] SCENE...
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "sandref/compare/compare.h"
#include "sandref/passes/frame.h"
#include "sandref/passes/frame_output.h"
#include "sandref/scene/scene_loader.h"

namespace {

using namespace sandref;

struct Row {
    double maxAbs = 0.0, p999 = 0.0, meanAbs = 0.0, meanRel = 0.0, differ = 0.0;
};

// Differences of a plane of `comps` values per pixel over the pixels `covered` marks.
Row differences(const Buffer<float>& f, const Buffer<float>& d, std::size_t comps,
                const std::vector<bool>& covered) {
    std::vector<double> diff;
    double rel = 0.0;
    std::size_t relCount = 0, differ = 0;
    for (std::size_t p = 0; p < covered.size(); ++p) {
        if (!covered[p]) {
            continue;
        }
        for (std::size_t c = 0; c < comps; ++c) {
            const double a = static_cast<double>(f[comps * p + c]);
            const double b = static_cast<double>(d[comps * p + c]);
            const double e = std::abs(a - b);
            diff.push_back(e);
            differ += a != b ? 1 : 0;
            if (std::abs(b) > 1e-3) {
                rel += e / std::abs(b);
                ++relCount;
            }
        }
    }
    Row r;
    if (diff.empty()) {
        return r;
    }
    double sum = 0.0;
    for (const double e : diff) {
        sum += e;
        r.maxAbs = std::max(r.maxAbs, e);
    }
    r.meanAbs = sum / static_cast<double>(diff.size());
    r.p999 = compare::nearestRankQuantile(diff, 0.999);
    r.meanRel = relCount > 0 ? rel / static_cast<double>(relCount) : 0.0;
    r.differ = static_cast<double>(differ) / static_cast<double>(diff.size());
    return r;
}

void print(const std::string& scene, const char* plane, const Row& r) {
    std::printf("| %s | %s | %.3g | %.3g | %.3g | %.3g | %.1f %% |\n", scene.c_str(), plane,
                r.maxAbs, r.p999, r.meanAbs, r.meanRel, 100.0 * r.differ);
}

} // namespace

int main(int argc, char** argv) {
    std::vector<std::string> scenes;
    std::string width = "1280", height = "720";
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if ((a == "--width" || a == "--height") && i + 1 < argc) {
            (a == "--width" ? width : height) = argv[++i];
        } else {
            scenes.push_back(a);
        }
    }
    if (scenes.empty()) {
        std::fprintf(stderr, "usage: frame_accuracy [--width W --height H] SCENE...\n");
        return 2;
    }
    std::printf(
        "| scene | plane | max abs | p99.9 abs | mean abs | mean rel | values that differ |\n");
    std::printf("|---|---|---|---|---|---|---|\n");
    try {
        for (const std::string& path : scenes) {
            const std::vector<Override> base{{"render.width", width}, {"render.height", height}};
            auto ov = base;
            ov.push_back({"render.precision", "double"});
            const Scene fs = loadScene(path, base);
            const Scene ds = loadScene(path, ov);
            RenderOptions o;
            o.keepDisplay = true;
            const Frame f = render(fs, o);
            const Frame d = render(ds, o);
            const std::size_t n = f.gbuffer.material.size();
            std::vector<bool> covered(n);
            for (std::size_t p = 0; p < n; ++p) {
                covered[p] = f.gbuffer.covered(p);
            }
            std::string name = path.substr(path.find_last_of('/') + 1);
            name = name.substr(0, name.find('.'));
            print(name, "beauty", differences(f.layers.beauty, d.layers.beauty, 4, covered));
            for (int l = 0; l < static_cast<int>(Layer::Count); ++l) {
                const auto& pf = f.layers.layer[static_cast<std::size_t>(l)];
                if (!pf.empty()) {
                    print(name, layerName(static_cast<Layer>(l)),
                          differences(pf, d.layers.layer[static_cast<std::size_t>(l)], 3, covered));
                }
            }
            print(name, "compose", differences(f.display, d.display, 3, covered));
            print(name, "N", differences(f.gbuffer.normal, d.gbuffer.normal, 3, covered));
            if (!f.layers.position.empty()) {
                print(name, "P", differences(f.layers.position, d.layers.position, 3, covered));
            }
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "frame_accuracy: %s\n", e.what());
        return 1;
    }
    return 0;
}

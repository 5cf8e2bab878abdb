// What the files of compareImages share (compare.cpp, layer_plan.cpp, layer_stats.cpp): a
// layer's plan of channels, its per-row sums, and the steps before and after the walk.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "sandref/compare/compare.h"

namespace sandref::compare::detail {

// One layer's channels: indices into the reference and the test image.
struct LayerPlan {
    std::string name;
    std::vector<int> ref, test;
};

// The layers of the comparison: the reference's channels grouped by layer, each with the test
// channel it is compared with (after --map), less --skip and outside --layers.
std::vector<LayerPlan> planLayers(const Image& ref, const Image& test, const CompareOptions& opt);

// Per-row sums of one layer, reduced row by row in order so that results do not depend on the
// thread count.
struct Acc {
    double sumAbs = 0.0, sumSq = 0.0, sumSqLdr = 0.0, sumAbsWithin = 0.0;
    std::size_t finite = 0, failed = 0, warned = 0, within = 0;
    std::size_t nanRef = 0, infRef = 0, nanTest = 0, infTest = 0;
    bool hardFailed = false, hardWarned = false;
    bool rgbDiffers = false; // a colour layer's R, G or B differs in its bits somewhere
    ValueAt max;
    int maxChannel = -1;

    void add(const Acc& o) {
        sumAbs += o.sumAbs;
        sumSq += o.sumSq;
        sumSqLdr += o.sumSqLdr;
        sumAbsWithin += o.sumAbsWithin;
        within += o.within;
        finite += o.finite;
        failed += o.failed;
        warned += o.warned;
        nanRef += o.nanRef;
        infRef += o.infRef;
        nanTest += o.nanTest;
        infTest += o.infTest;
        hardFailed = hardFailed || o.hardFailed;
        hardWarned = hardWarned || o.hardWarned;
        rgbDiffers = rgbDiffers || o.rgbDiffers;
        if (o.maxChannel >= 0 && (maxChannel < 0 || o.max.error > max.error)) {
            max = o.max;
            maxChannel = o.maxChannel;
        }
    }
};

// Whether the layer has R, G and B; rgb[k] is then the index in plan.ref of each.
bool isColorLayer(const Image& ref, const LayerPlan& plan, int rgb[3]);

// The layer's FLIP into ls.flip (its map into *map when given), or a note why it is not
// computed. `rgbEqual`: the layer's R, G, B have the same bits in both images at every judged
// pixel, so (with the same encoding) the test's plane is the reference's.
void computeFlip(const Image& ref, const Image& test, const LayerPlan& plan, const int rgb[3],
                 bool rgbEqual, const CompareOptions& opt, LayerStats& ls, std::vector<float>* map);

// The layer's verdict and its reasons from its statistics and thresholds.
void decide(LayerStats& ls);

// The layer's statistics from its summed rows (`names`: its channels, for the maximum's).
void finish(LayerStats& ls, const Acc& a, const std::vector<std::string>& names);

// The report's description of the default rule.
std::string defaultRule(const Thresholds& t);

} // namespace sandref::compare::detail

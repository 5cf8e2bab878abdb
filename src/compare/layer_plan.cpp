// Which channels are compared: the layers of the reference, the test's channel for each, and
// whether a layer is a colour layer (docs/compare.md, "Inputs and channel matching").
#include <algorithm>
#include <string>
#include <vector>

#include "compare_internal.h"
#include "sandref/core/error.h"

namespace sandref::compare {

std::string layerOf(const std::string& channel) {
    const auto dot = channel.rfind('.');
    if (dot != std::string::npos) {
        return channel.substr(0, dot);
    }
    if (channel == "R" || channel == "G" || channel == "B" || channel == "A") {
        return "beauty";
    }
    return channel;
}

namespace detail {

std::vector<LayerPlan> planLayers(const Image& ref, const Image& test, const CompareOptions& opt) {
    // The test's channel names as the reference calls them.
    std::vector<std::string> testNames = test.channels;
    for (const auto& [from, to] : opt.channelMap) {
        const int i = test.channelIndex(from);
        if (i < 0) {
            throw InputError(test.file + ": --map names channel '" + from +
                             "', which the test image does not have");
        }
        testNames[static_cast<std::size_t>(i)] = to;
    }
    for (const std::string& l : opt.layers) {
        const bool found = std::any_of(ref.channels.begin(), ref.channels.end(),
                                       [&](const std::string& c) { return layerOf(c) == l; });
        if (!found) {
            std::string have;
            std::vector<std::string> seen;
            for (const std::string& c : ref.channels) {
                if (std::find(seen.begin(), seen.end(), layerOf(c)) == seen.end()) {
                    seen.push_back(layerOf(c));
                    have += (have.empty() ? "" : ", ") + layerOf(c);
                }
            }
            throw InputError(ref.file + ": has no layer '" + l + "' (its layers: " + have + ")");
        }
    }
    std::vector<LayerPlan> plans;
    for (std::size_t c = 0; c < ref.channels.size(); ++c) {
        const std::string& name = ref.channels[c];
        const std::string layer = layerOf(name);
        if (std::find(opt.skipChannels.begin(), opt.skipChannels.end(), name) !=
            opt.skipChannels.end()) {
            continue;
        }
        if (!opt.layers.empty() &&
            std::find(opt.layers.begin(), opt.layers.end(), layer) == opt.layers.end()) {
            continue;
        }
        const auto t = std::find(testNames.begin(), testNames.end(), name);
        if (t == testNames.end()) {
            throw InputError(test.file + ": has no channel '" + name + "' (the reference " +
                             ref.file +
                             " has it; select layers with --layers or rename "
                             "channels with --map)");
        }
        auto it = std::find_if(plans.begin(), plans.end(),
                               [&](const LayerPlan& p) { return p.name == layer; });
        if (it == plans.end()) {
            plans.push_back({layer, {}, {}});
            it = plans.end() - 1;
        }
        it->ref.push_back(static_cast<int>(c));
        it->test.push_back(static_cast<int>(t - testNames.begin()));
    }
    if (opt.layers.empty()) {
        for (std::size_t i = 0; i < testNames.size(); ++i) {
            if (ref.channelIndex(testNames[i]) < 0) {
                throw InputError(test.file + ": has channel '" + test.channels[i] +
                                 "', which the reference " + ref.file +
                                 " does not have (select layers with --layers)");
            }
        }
    }
    return plans;
}

bool isColorLayer(const Image& ref, const LayerPlan& plan, int rgb[3]) {
    const std::string prefix = plan.name == "beauty" ? "" : plan.name + ".";
    const char* names[3] = {"R", "G", "B"};
    for (int k = 0; k < 3; ++k) {
        rgb[k] = -1;
        for (std::size_t i = 0; i < plan.ref.size(); ++i) {
            if (ref.channels[static_cast<std::size_t>(plan.ref[i])] == prefix + names[k]) {
                rgb[k] = static_cast<int>(i);
            }
        }
        if (rgb[k] < 0) {
            return false;
        }
    }
    return true;
}

} // namespace detail

} // namespace sandref::compare

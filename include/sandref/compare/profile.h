// Tolerance profiles (docs/compare.md, "Profiles"): the rules of docs/gpu-agreement.md as data,
// shipped as JSON files in profiles/ and installed beside the sandref binary. A profile is a
// tolerance file (compare.h, readToleranceFile) with more top-level keys: which pixels are
// judged, which layers are compared, the FLIP mode, and switches that choose rows from the
// reference's scene (its EXR header `sandref:settings`).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sandref/compare/compare.h"

namespace sandref::compare {

// A row of spec §12.3: a value passes when |test - ref| <= abs + rel |ref|.
struct ToleranceRow {
    double abs = 0.0, rel = 0.0;
};
using ToleranceRows = std::map<std::string, ToleranceRow>;

// A condition on the reference that turns a switch on.
struct ProfileCondition {
    enum class Kind : std::uint8_t {
        HasLayer,          // the reference has a channel of layer `name`
        PointLights,       // the scene has a point light of intensity > 0
        LobeExponentAbove, // a sand material's enabled lobe `name` has an exponent > `value`
    };
    Kind kind = Kind::HasLayer;
    std::string name;
    double value = 0.0;
};

struct ProfileSwitch {
    ProfileCondition when;
    std::string description; // what it does, for the report's rule line
    ThresholdPatch defaults;
    std::map<std::string, ThresholdPatch> layers;
};

struct Profile {
    std::string name; // the file's stem
    std::string file, description, summary;
    ToleranceFile thresholds;
    std::vector<std::string> compare;           // layers compared without --layers; empty: all
    std::vector<std::string> skipChannels;      // "skip-channels": channels not compared
    bool coverage = false;                      // judge only the reference's A = 1 pixels
    std::optional<std::size_t> coverageDiffers; // fail when more test pixels' A differs
    std::optional<FlipMode> flip;
    std::vector<ProfileSwitch> switches;
};

// Reads a profile. Throws InputError "<path>: <json path>: <problem>".
[[nodiscard]] Profile readProfile(const std::string& path);

// The profiles (*.json) of `dir`, by name, sorted; empty when it has none.
[[nodiscard]] std::vector<std::string> profileNames(const std::string& dir);

// Sets `opt` from the profile for comparing against `ref`: the patches (its default, its layers,
// then each switch that is on), the layers (those of `compare` that `ref` has, unless
// `opt.layers` is set), the coverage check, the FLIP mode, and opt.profile / opt.rule. With
// `coverage`, `opt.judged` is the reference's A = 1 unless already set (--mask). Throws
// InputError naming `ref` when it lacks what the profile needs (channel A, sandref:settings).
void applyProfile(const Profile& p, const Image& ref, CompareOptions& opt);

// The pieces of a tolerance file's parser that profiles share (options.cpp).
[[nodiscard]] nlohmann::json readJsonFile(const std::string& path);
[[nodiscard]] ToleranceRows readToleranceRows(const std::string& path, const nlohmann::json& j);
[[nodiscard]] ThresholdPatch readThresholdPatch(const std::string& path, const std::string& where,
                                                const nlohmann::json& j, const ToleranceRows& rows);

} // namespace sandref::compare

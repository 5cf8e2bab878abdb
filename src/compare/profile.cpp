// Tolerance profiles: the reader and the switches that read the reference's scene.
#include "sandref/compare/profile.h"

#include <algorithm>
#include <filesystem>

#include "sandref/core/error.h"

namespace sandref::compare {

namespace {

using nlohmann::json;

std::string expectString(const std::string& path, const std::string& at, const json& v) {
    if (!v.is_string()) {
        throw InputError(path + ": " + at + ": expected a string");
    }
    return v.get<std::string>();
}

ProfileCondition readCondition(const std::string& path, const std::string& at, const json& j) {
    if (!j.is_object() || j.size() != 1) {
        throw InputError(path + ": " + at +
                         ": expected one of {\"hasLayer\": NAME}, {\"pointLights\": true}, "
                         "{\"lobeExponentAbove\": {\"lobe\": NAME, \"value\": X}}");
    }
    ProfileCondition c;
    const std::string k = j.begin().key();
    const json& v = j.begin().value();
    if (k == "hasLayer") {
        c.kind = ProfileCondition::Kind::HasLayer;
        c.name = expectString(path, at + ".hasLayer", v);
    } else if (k == "pointLights") {
        if (v != true) {
            throw InputError(path + ": " + at + ".pointLights: expected true");
        }
        c.kind = ProfileCondition::Kind::PointLights;
    } else if (k == "lobeExponentAbove") {
        static const char* kLobes[] = {"glint", "ocean", "sparkle"};
        if (!v.is_object() || !v.contains("lobe") || !v.contains("value") ||
            !v["value"].is_number() || v.size() != 2) {
            throw InputError(path + ": " + at +
                             ".lobeExponentAbove: expected {\"lobe\": NAME, \"value\": X}");
        }
        c.kind = ProfileCondition::Kind::LobeExponentAbove;
        c.name = expectString(path, at + ".lobeExponentAbove.lobe", v["lobe"]);
        if (std::find(std::begin(kLobes), std::end(kLobes), c.name) == std::end(kLobes)) {
            throw InputError(path + ": " + at + ".lobeExponentAbove.lobe: unknown lobe '" + c.name +
                             "' (expected glint, ocean or sparkle)");
        }
        c.value = v["value"].get<double>();
    } else {
        throw InputError(path + ": " + at + ": unknown condition '" + k +
                         "' (expected hasLayer, pointLights or lobeExponentAbove)");
    }
    return c;
}

std::map<std::string, ThresholdPatch> readLayers(const std::string& path, const std::string& at,
                                                 const json& j, const ToleranceRows& rows) {
    if (!j.is_object()) {
        throw InputError(path + ": " + at + ": expected an object of layer names");
    }
    std::map<std::string, ThresholdPatch> out;
    for (auto l = j.begin(); l != j.end(); ++l) {
        out[l.key()] = readThresholdPatch(path, at + "." + l.key(), *l, rows);
    }
    return out;
}

// The resolved scene of the reference's header, parsed once; throws when a switch needs it
// and it is missing.
const json& settings(const Image& ref, const Profile& p, std::optional<json>& cache) {
    if (!cache) {
        if (ref.settings.empty()) {
            throw InputError(ref.file +
                             ": has no sandref:settings header (the resolved scene), "
                             "which profile '" +
                             p.name +
                             "' reads for its lights and lobe exponents; use a reference "
                             "rendered by sandref");
        }
        try {
            cache = json::parse(ref.settings);
        } catch (const json::parse_error&) {
            throw InputError(ref.file + ": its sandref:settings header is not valid JSON");
        }
    }
    return *cache;
}

bool conditionHolds(const ProfileCondition& c, const Image& ref, const Profile& p,
                    std::optional<json>& cache) {
    switch (c.kind) {
    case ProfileCondition::Kind::HasLayer:
        return std::any_of(ref.channels.begin(), ref.channels.end(),
                           [&](const std::string& ch) { return layerOf(ch) == c.name; });
    case ProfileCondition::Kind::PointLights: {
        const json& s = settings(ref, p, cache);
        for (const json& l : s.value("lights", json::array())) {
            if (l.value("type", "") == "point" && l.value("intensity", 0.0) > 0.0) {
                return true;
            }
        }
        return false;
    }
    case ProfileCondition::Kind::LobeExponentAbove: {
        const json& s = settings(ref, p, cache);
        const json materials = s.value("materials", json::object());
        for (const json& m : materials) {
            if (!m.value("sand", true) || !m.contains(c.name)) {
                continue;
            }
            const json& lobe = m.at(c.name);
            if (lobe.value("enabled", true) && lobe.value("exponent", 0.0) > c.value) {
                return true;
            }
        }
        return false;
    }
    }
    return false;
}

} // namespace

Profile readProfile(const std::string& path) {
    const json j = readJsonFile(path);
    if (!j.is_object()) {
        throw InputError(path + ": expected a profile object");
    }
    Profile p;
    p.file = path;
    p.name = std::filesystem::path(path).stem().string();
    p.thresholds = readToleranceFile(path);
    const ToleranceRows rows = readToleranceRows(path, j);
    if (!j.contains("description")) {
        throw InputError(path + ": description: missing (a profile says what it is for)");
    }
    p.description = expectString(path, "description", j["description"]);
    if (j.contains("summary")) {
        p.summary = expectString(path, "summary", j["summary"]);
    }
    if (j.contains("coverage")) {
        const std::string c = expectString(path, "coverage", j["coverage"]);
        if (c != "A" && c != "all") {
            throw InputError(path + ": coverage: expected \"A\" or \"all\"");
        }
        p.coverage = c == "A";
    }
    if (j.contains("coverage-differs")) {
        const json& v = j["coverage-differs"];
        if (!v.is_number_unsigned()) {
            throw InputError(path + ": coverage-differs: expected a whole number >= 0");
        }
        p.coverageDiffers = v.get<std::size_t>();
    }
    if (j.contains("compare")) {
        const json& v = j["compare"];
        if (!v.is_array()) {
            throw InputError(path + ": compare: expected an array of layer names");
        }
        for (std::size_t i = 0; i < v.size(); ++i) {
            p.compare.push_back(expectString(path, "compare[" + std::to_string(i) + "]", v[i]));
        }
    }
    if (j.contains("skip-channels")) {
        const json& v = j["skip-channels"];
        if (!v.is_array()) {
            throw InputError(path + ": skip-channels: expected an array of channel names");
        }
        for (std::size_t i = 0; i < v.size(); ++i) {
            p.skipChannels.push_back(
                expectString(path, "skip-channels[" + std::to_string(i) + "]", v[i]));
        }
    }
    if (j.contains("flip")) {
        const std::string f = expectString(path, "flip", j["flip"]);
        static const std::pair<const char*, FlipMode> kModes[] = {{"auto", FlipMode::Auto},
                                                                  {"ldr", FlipMode::Ldr},
                                                                  {"hdr", FlipMode::Hdr},
                                                                  {"off", FlipMode::Off}};
        const auto* m = std::find_if(std::begin(kModes), std::end(kModes),
                                     [&](const auto& e) { return f == e.first; });
        if (m == std::end(kModes)) {
            throw InputError(path + ": flip: expected auto, ldr, hdr or off");
        }
        p.flip = m->second;
    }
    if (j.contains("switches")) {
        const json& v = j["switches"];
        if (!v.is_array()) {
            throw InputError(path + ": switches: expected an array");
        }
        for (std::size_t i = 0; i < v.size(); ++i) {
            const std::string at = "switches[" + std::to_string(i) + "]";
            const json& s = v[i];
            if (!s.is_object() || !s.contains("if")) {
                throw InputError(path + ": " + at + ": expected an object with \"if\"");
            }
            ProfileSwitch sw;
            for (auto it = s.begin(); it != s.end(); ++it) {
                const std::string& k = it.key();
                if (k == "if") {
                    sw.when = readCondition(path, at + ".if", *it);
                } else if (k == "description") {
                    sw.description = expectString(path, at + ".description", *it);
                } else if (k == "default") {
                    sw.defaults = readThresholdPatch(path, at + ".default", *it, rows);
                } else if (k == "layers") {
                    sw.layers = readLayers(path, at + ".layers", *it, rows);
                } else {
                    throw InputError(path + ": " + at + "." + k +
                                     ": unknown key (expected if, description, default or "
                                     "layers)");
                }
            }
            p.switches.push_back(std::move(sw));
        }
    }
    return p;
}

std::vector<std::string> profileNames(const std::string& dir) {
    std::vector<std::string> names;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
        if (e.path().extension() == ".json") {
            names.push_back(e.path().stem().string());
        }
    }
    std::sort(names.begin(), names.end());
    return names;
}

void applyProfile(const Profile& p, const Image& ref, CompareOptions& opt) {
    opt.profile = p.name;
    std::string rule = p.name + ": " + (p.summary.empty() ? p.description : p.summary);
    std::vector<std::pair<std::string, ThresholdPatch>> patches;
    patches.emplace_back("", p.thresholds.defaults);
    for (const auto& [layer, patch] : p.thresholds.layers) {
        patches.emplace_back(layer, patch);
    }
    std::optional<json> cache;
    for (const ProfileSwitch& s : p.switches) {
        bool on = false;
        try {
            on = conditionHolds(s.when, ref, p, cache);
        } catch (const json::exception& e) {
            throw InputError(ref.file + ": sandref:settings: not a resolved scene (" +
                             std::string(e.what()) + ")");
        }
        if (!on) {
            continue;
        }
        patches.emplace_back("", s.defaults);
        for (const auto& [layer, patch] : s.layers) {
            patches.emplace_back(layer, patch);
        }
        if (!s.description.empty()) {
            rule += "; " + s.description;
        }
    }
    // The profile's patches come before whatever the caller set (tolerance file, options).
    patches.insert(patches.end(), opt.patches.begin(), opt.patches.end());
    opt.patches = std::move(patches);
    if (opt.layers.empty() && !p.compare.empty()) {
        for (const std::string& l : p.compare) {
            const bool has = std::any_of(ref.channels.begin(), ref.channels.end(),
                                         [&](const std::string& c) { return layerOf(c) == l; });
            if (has) {
                opt.layers.push_back(l);
            }
        }
        if (opt.layers.empty()) {
            throw InputError(ref.file + ": has none of the layers profile '" + p.name +
                             "' compares");
        }
    }
    if (p.coverage && opt.judged.empty()) {
        const int a = ref.channelIndex("A");
        if (a < 0) {
            throw InputError(ref.file + ": has no channel A, so profile '" + p.name +
                             "' cannot tell the covered pixels (give --mask FILE)");
        }
        const std::size_t nc = ref.channels.size();
        opt.judged.resize(ref.pixels());
        for (std::size_t i = 0; i < ref.pixels(); ++i) {
            opt.judged[i] = ref.values[i * nc + static_cast<std::size_t>(a)] == 1.0f ? 1 : 0;
        }
    }
    if (p.coverageDiffers) {
        opt.maxCoverageDiffers = p.coverageDiffers;
    }
    opt.skipChannels.insert(opt.skipChannels.end(), p.skipChannels.begin(), p.skipChannels.end());
    if (p.flip) {
        opt.flip.mode = *p.flip;
    }
    opt.rule = rule;
}

} // namespace sandref::compare

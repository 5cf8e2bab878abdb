// Tolerance files and channel maps: the two inputs of a comparison that are files of their own.
#include <algorithm>
#include <cmath>
#include <string_view>
#include <utility>

#include <nlohmann/json.hpp>

#include "sandref/compare/compare.h"
#include "sandref/core/error.h"
#include "sandref/core/files.h"

namespace sandref::compare {

namespace {

constexpr std::size_t kMaxJsonBytes = 16u << 20;

nlohmann::json readJson(const std::string& path) {
    const FileBytes f = readFileBounded(path, kMaxJsonBytes, false);
    if (!f.problem.empty()) {
        throw InputError(path + ": " + f.problem);
    }
    if (f.tooLarge) {
        throw InputError(path + ": larger than 16 MiB");
    }
    try {
        return nlohmann::json::parse(f.bytes);
    } catch (const nlohmann::json::parse_error& e) {
        // e.byte is where the parser stopped; count lines up to it for the usual file:line form.
        int line = 1;
        for (std::size_t i = 0; i < f.bytes.size() && i + 1 < e.byte; ++i) {
            line += f.bytes[i] == '\n' ? 1 : 0;
        }
        throw InputError(formatInputError(path, line, "", "not valid JSON"));
    }
}

ThresholdPatch readPatch(const std::string& path, const std::string& where,
                         const nlohmann::json& j) {
    if (!j.is_object()) {
        throw InputError(path + ": " + where + ": expected an object");
    }
    ThresholdPatch p;
    for (auto it = j.begin(); it != j.end(); ++it) {
        const std::string& k = it.key();
        const std::string at = where + "." + k;
        auto number = [&]() {
            if (!it->is_number()) {
                throw InputError(path + ": " + at + ": expected a number");
            }
            const double v = it->get<double>();
            if (!std::isfinite(v) || v < 0.0) {
                throw InputError(path + ": " + at + ": expected a finite number >= 0");
            }
            return v;
        };
        // The thresholds that are plain numbers, by their key.
        static constexpr std::pair<std::string_view, std::optional<double> ThresholdPatch::*>
            kNumbers[] = {{"fail", &ThresholdPatch::fail},
                          {"failrelative", &ThresholdPatch::failrelative},
                          {"failpercent", &ThresholdPatch::failpercent},
                          {"hardfail", &ThresholdPatch::hardfail},
                          {"warn", &ThresholdPatch::warn},
                          {"warnrelative", &ThresholdPatch::warnrelative},
                          {"warnpercent", &ThresholdPatch::warnpercent},
                          {"hardwarn", &ThresholdPatch::hardwarn},
                          {"flip-mean", &ThresholdPatch::flipMean},
                          {"flip-max", &ThresholdPatch::flipMax}};
        const auto* num = std::find_if(std::begin(kNumbers), std::end(kNumbers),
                                       [&k](const auto& e) { return e.first == k; });
        if (num != std::end(kNumbers)) {
            p.*(num->second) = number();
        } else if (k == "hardscale") {
            if (!it->is_boolean()) {
                throw InputError(path + ": " + at + ": expected true or false");
            }
            p.hardScalesWithReference = it->get<bool>();
        } else if (k == "shift") {
            if (!it->is_number_integer() || it->get<long long>() < 0 || it->get<long long>() > 64) {
                throw InputError(path + ": " + at + ": expected a whole number from 0 to 64");
            }
            p.shift = it->get<int>();
        } else {
            throw InputError(path + ": " + at +
                             ": unknown key (expected fail, failrelative, failpercent, hardfail, "
                             "warn, warnrelative, warnpercent, hardwarn, hardscale, shift, "
                             "flip-mean or flip-max)");
        }
    }
    return p;
}

} // namespace

ToleranceFile readToleranceFile(const std::string& path) {
    const nlohmann::json j = readJson(path);
    if (!j.is_object()) {
        throw InputError(path + ": expected an object with \"default\" and/or \"layers\"");
    }
    ToleranceFile t;
    for (auto it = j.begin(); it != j.end(); ++it) {
        if (it.key() == "default") {
            t.defaults = readPatch(path, "default", *it);
        } else if (it.key() == "layers") {
            if (!it->is_object()) {
                throw InputError(path + ": layers: expected an object of layer names");
            }
            for (auto l = it->begin(); l != it->end(); ++l) {
                t.layers[l.key()] = readPatch(path, "layers." + l.key(), *l);
            }
        } else {
            throw InputError(path + ": " + it.key() + ": unknown key (expected default or layers)");
        }
    }
    return t;
}

std::vector<std::pair<std::string, std::string>> parseChannelMap(const std::string& text) {
    std::vector<std::pair<std::string, std::string>> out;
    auto add = [&](const std::string& from, const std::string& to, const std::string& where) {
        if (from.empty() || to.empty()) {
            throw InputError(where + ": expected TEST=REF channel names");
        }
        for (const auto& [f, t] : out) {
            if (f == from) {
                throw InputError(where + ": channel '" + from + "' is mapped twice");
            }
        }
        out.emplace_back(from, to);
    };
    if (text.find('=') != std::string::npos) {
        std::size_t start = 0;
        while (start <= text.size()) {
            const std::size_t comma = std::min(text.find(',', start), text.size());
            const std::string item = text.substr(start, comma - start);
            const std::size_t eq = item.find('=');
            if (eq == std::string::npos) {
                throw InputError("--map " + text + ": '" + item + "': expected TEST=REF");
            }
            add(item.substr(0, eq), item.substr(eq + 1), "--map " + text);
            start = comma + 1;
        }
        return out;
    }
    const nlohmann::json j = readJson(text);
    if (!j.is_object()) {
        throw InputError(text + ": expected an object {\"TEST channel\": \"REF channel\", ...}");
    }
    for (auto it = j.begin(); it != j.end(); ++it) {
        if (!it->is_string()) {
            throw InputError(text + ": " + it.key() + ": expected a channel name (a string)");
        }
        add(it.key(), it->get<std::string>(), text);
    }
    return out;
}

} // namespace sandref::compare

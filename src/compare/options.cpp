// Tolerance files and channel maps: the two inputs of a comparison that are files of their own.
#include <algorithm>
#include <cmath>
#include <string_view>
#include <utility>

#include <nlohmann/json.hpp>

#include "sandref/compare/compare.h"
#include "sandref/compare/profile.h"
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

} // namespace

ThresholdPatch readThresholdPatch(const std::string& path, const std::string& where,
                                  const nlohmann::json& j, const ToleranceRows& rows) {
    if (!j.is_object()) {
        throw InputError(path + ": " + where + ": expected an object");
    }
    ThresholdPatch p;
    const auto rowNamed = [&](const std::string& at, const nlohmann::json& v) {
        if (!v.is_string()) {
            throw InputError(path + ": " + at + ": expected the name of a row");
        }
        const auto r = rows.find(v.get<std::string>());
        if (r == rows.end()) {
            std::string names;
            for (const auto& [n, row] : rows) {
                names += (names.empty() ? "" : ", ") + n;
            }
            throw InputError(path + ": " + at + ": unknown row '" + v.get<std::string>() +
                             "' (the file's rows: " + (names.empty() ? "none" : names) + ")");
        }
        return r->second;
    };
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
        } else if (k == "inrow-mean") {
            p.inrowMean = number();
        } else if (k == "rule") {
            if (!it->is_string() || (*it != "idiff" && *it != "row")) {
                throw InputError(path + ": " + at + ": expected \"idiff\" or \"row\"");
            }
            p.rule = *it == "row" ? ValueRule::Row : ValueRule::Idiff;
        } else if (k == "row") {
            // A row of spec §12.3 by name: |d| <= abs + rel |ref| fails neither test.
            const ToleranceRow r = rowNamed(at, *it);
            p.fail = p.warn = r.abs;
            p.failrelative = p.warnrelative = r.rel;
            p.rule = ValueRule::Row;
        } else if (k == "where") {
            if (!it->is_object() || !it->contains("channel") || !(*it)["channel"].is_string() ||
                !it->contains("atLeast") || !(*it)["atLeast"].is_number()) {
                throw InputError(path + ": " + at +
                                 ": expected {\"channel\": NAME, \"atLeast\": NUMBER, "
                                 "\"row\": NAME}");
            }
            WhereThresholds w;
            w.channel = (*it)["channel"].get<std::string>();
            w.atLeast = (*it)["atLeast"].get<double>();
            for (auto e = it->begin(); e != it->end(); ++e) {
                if (e.key() == "row") {
                    const ToleranceRow r = rowNamed(at + ".row", *e);
                    w.fail = r.abs;
                    w.failrelative = r.rel;
                } else if (e.key() == "fail" || e.key() == "failrelative") {
                    if (!e->is_number() || e->get<double>() < 0.0) {
                        throw InputError(path + ": " + at + "." + e.key() +
                                         ": expected a finite number >= 0");
                    }
                    (e.key() == "fail" ? w.fail : w.failrelative) = e->get<double>();
                } else if (e.key() != "channel" && e.key() != "atLeast") {
                    throw InputError(path + ": " + at + "." + e.key() +
                                     ": unknown key (expected channel, atLeast, row, fail or "
                                     "failrelative)");
                }
            }
            p.where = w;
        } else {
            throw InputError(path + ": " + at +
                             ": unknown key (expected fail, failrelative, failpercent, hardfail, "
                             "warn, warnrelative, warnpercent, hardwarn, hardscale, shift, "
                             "flip-mean, flip-max, rule, row, inrow-mean or where)");
        }
    }
    return p;
}

ToleranceRows readToleranceRows(const std::string& path, const nlohmann::json& j) {
    ToleranceRows rows;
    const auto it = j.find("rows");
    if (it == j.end()) {
        return rows;
    }
    if (!it->is_object()) {
        throw InputError(path + ": rows: expected an object of named rows");
    }
    for (auto r = it->begin(); r != it->end(); ++r) {
        const std::string at = "rows." + r.key();
        if (!r->is_object() || r->size() != 2 || !r->contains("abs") || !r->contains("rel") ||
            !(*r)["abs"].is_number() || !(*r)["rel"].is_number() || (*r)["abs"].get<double>() < 0 ||
            (*r)["rel"].get<double>() < 0) {
            throw InputError(path + ": " + at + ": expected {\"abs\": X, \"rel\": Y}, X, Y >= 0");
        }
        rows[r.key()] = {(*r)["abs"].get<double>(), (*r)["rel"].get<double>()};
    }
    return rows;
}

nlohmann::json readJsonFile(const std::string& path) {
    return readJson(path);
}

namespace {

// The top-level keys of a profile (compare/profile.h), which a tolerance file may carry.
bool isProfileKey(const std::string& k) {
    return k == "description" || k == "summary" || k == "coverage" || k == "coverage-differs" ||
           k == "compare" || k == "flip" || k == "switches" || k == "rows" || k == "skip-channels";
}

} // namespace

ToleranceFile readToleranceFile(const std::string& path) {
    const nlohmann::json j = readJson(path);
    if (!j.is_object()) {
        throw InputError(path + ": expected an object with \"default\" and/or \"layers\"");
    }
    ToleranceFile t;
    const ToleranceRows rows = readToleranceRows(path, j);
    for (auto it = j.begin(); it != j.end(); ++it) {
        if (it.key() == "default") {
            t.defaults = readThresholdPatch(path, "default", *it, rows);
        } else if (it.key() == "layers") {
            if (!it->is_object()) {
                throw InputError(path + ": layers: expected an object of layer names");
            }
            for (auto l = it->begin(); l != it->end(); ++l) {
                t.layers[l.key()] = readThresholdPatch(path, "layers." + l.key(), *l, rows);
            }
        } else if (!isProfileKey(it.key())) {
            throw InputError(path + ": " + it.key() +
                             ": unknown key (expected default, layers, rows, or a profile's "
                             "description, summary, coverage, coverage-differs, compare, "
                             "skip-channels, flip, switches)");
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

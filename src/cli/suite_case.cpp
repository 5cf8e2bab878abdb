// A suite's case as a value (docs/suites.md, "Plan, task, merge, report"): the render
// arguments it stands for, its manifest form (caseToJson / caseFromJson, the round trip a task's
// line makes), and the selection of cases by tags. Reading and checking a suite file is
// suite_file.cpp.
#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "suite.h"

namespace sandref::cli::suite {

std::vector<std::string> Case::args() const {
    std::vector<std::string> a;
    if (truth) {
        a.emplace_back("--truth");
    }
    const auto opt = [&](const char* name, const std::optional<std::string>& v) {
        if (v) {
            a.emplace_back(name);
            a.push_back(*v);
        }
    };
    opt("--width", width);
    opt("--height", height);
    opt("--sampling", sampling);
    opt("--spp", spp);
    opt("--precision", precision);
    if (interpolation) {
        a.emplace_back("--set");
        a.push_back("render.interpolation=" + *interpolation);
    }
    for (const auto& [k, v] : sets) {
        a.emplace_back("--set");
        a.push_back(k + "=" + v);
    }
    return a;
}

Json caseToJson(const Case& c) {
    Json j = Json::object();
    j["id"] = c.id;
    j["scene"] = c.scene;
    Json sets = Json::object();
    for (const auto& [k, v] : c.sets) {
        sets[k] = Json::parse(v);
    }
    j["set"] = sets;
    if (c.width && c.height) {
        j["size"] = *c.width + "x" + *c.height;
    }
    const auto opt = [&](const char* k, const std::optional<std::string>& v) {
        if (v) {
            j[k] = *v;
        }
    };
    opt("sampling", c.sampling);
    opt("interpolation", c.interpolation);
    opt("precision", c.precision);
    if (c.spp) {
        j["spp"] = std::stoi(*c.spp);
    }
    j["truth"] = c.truth;
    Json t = Json::object();
    if (!c.testPath.empty()) {
        t["path"] = c.testPath;
    } else {
        t["command"] = c.testCommand;
        t["shell"] = c.shell;
    }
    t["timeout"] = c.timeout;
    j["test"] = t;
    j["judge"] = c.judge;
    j["tags"] = c.tags;
    if (c.xfail) {
        j["xfail"] = {{"reason", c.xfail->reason}, {"hash", c.xfail->hash}};
    }
    j["regions"] = c.regions;
    return j;
}

Case caseFromJson(const Json& j) {
    Case c;
    c.id = j.at("id").get<std::string>();
    c.scene = j.at("scene").get<std::string>();
    if (j.contains("set")) {
        for (const auto& s : j["set"].items()) {
            c.sets.emplace_back(s.key(), s.value().dump());
        }
    }
    if (j.contains("size")) {
        const std::string s = j["size"].get<std::string>();
        c.width = s.substr(0, s.find('x'));
        c.height = s.substr(s.find('x') + 1);
    }
    const auto opt = [&](const char* k, std::optional<std::string>& v) {
        if (j.contains(k)) {
            v = j[k].is_string() ? j[k].get<std::string>() : j[k].dump();
        }
    };
    opt("sampling", c.sampling);
    opt("interpolation", c.interpolation);
    opt("precision", c.precision);
    opt("spp", c.spp);
    c.truth = j.value("truth", false);
    const Json& t = j.at("test");
    c.testPath = t.value("path", "");
    c.testCommand = t.value("command", "");
    c.shell = t.value("shell", false);
    c.timeout = t.value("timeout", 600.0);
    c.judge = j.value("judge", Json::object());
    if (j.contains("tags")) {
        c.tags = j["tags"].get<std::vector<std::string>>();
    }
    if (j.contains("xfail")) {
        c.xfail = Xfail{j["xfail"].at("reason").get<std::string>(),
                        j["xfail"].at("hash").get<std::string>()};
    }
    c.regions = j.value("regions", 0);
    return c;
}

std::vector<const Case*> selectCases(const Suite& s, const std::vector<std::string>& tags) {
    std::vector<const Case*> out;
    for (const Case& c : s.cases) {
        if (std::all_of(tags.begin(), tags.end(), [&](const std::string& t) {
                return std::find(c.tags.begin(), c.tags.end(), t) != c.tags.end();
            })) {
            out.push_back(&c);
        }
    }
    return out;
}

} // namespace sandref::cli::suite

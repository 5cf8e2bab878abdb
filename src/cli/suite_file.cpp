// Reading a suite file (docs/suites.md, "The suite file"): checked like a scene file, through
// the scene loader's reader and messages (sandref/scene/json_file.h). Every fragment a case is
// made of (the defaults, a matrix's base and axis values, an explicit case) is checked where it
// is written, so an error names its own line; then the fragments are merged into cases.
#include <algorithm>
#include <filesystem>
#include <map>
#include <set>

#include "sandref/compare/profile.h"
#include "sandref/core/error.h"
#include "sandref/scene/json_file.h"
#include "suite.h"

namespace sandref::cli::suite {

namespace {

namespace fs = std::filesystem;

inline constexpr std::size_t kMaxSuiteBytes = std::size_t{16} << 20;

const std::vector<std::string_view> kCaseKeys = {
    "id",        "scene", "set",  "size",  "sampling", "interpolation", "spp",
    "precision", "truth", "test", "judge", "tags",     "xfail",         "regions"};
const std::vector<std::string_view> kSamplings = {"perMap", "nearestLod0", "trilinear", "aniso2",
                                                  "aniso4", "aniso8",      "aniso16"};

// Where case fragments are checked and merged.
class Reader {
public:
    explicit Reader(const JsonFile& f) : jf(f), dir(fs::absolute(f.file()).parent_path()) {}

    const JsonFile& jf;
    fs::path dir;      // the suite file's folder: relative paths start there
    fs::path sceneDir; // "scenes": where a scene given by name is
    std::string sceneDirKey;

    // Checks a fragment of case keys (`withId`: an explicit case, whose id is required).
    void checkFragment(const Json& j, const std::string& path, bool withId) const {
        std::vector<std::string_view> keys = kCaseKeys;
        if (!withId) {
            keys.erase(keys.begin()); // ids of matrix cases are generated
        }
        jf.checkKeys(j, path, keys);
        for (const auto& item : j.items()) {
            const std::string& k = item.key();
            const Json& v = item.value();
            const std::string at = JsonFile::key(path, k);
            if (JsonFile::isComment(k)) {
                continue;
            }
            checkValue(k, v, at);
        }
    }

    // One case key's value.
    void checkValue(const std::string& k, const Json& v, const std::string& at) const {
        if (k == "id") {
            checkId(v, at);
        } else if (k == "scene") {
            if (jf.string(v, at).empty()) {
                jf.fail(at, "expected a scene file or name, got an empty string");
            }
        } else if (k == "set") {
            jf.object(v, at);
            for (const auto& s : v.items()) {
                if (s.key().empty()) {
                    jf.fail(JsonFile::key(at, s.key()), "expected a scene path");
                }
            }
        } else if (k == "size") {
            parseSize(v, at);
        } else if (k == "sampling") {
            (void)jf.oneOf(v, at, kSamplings);
        } else if (k == "interpolation") {
            (void)jf.oneOf(v, at, {"snapped", "unsnapped"});
        } else if (k == "precision") {
            (void)jf.oneOf(v, at, {"float", "double"});
        } else if (k == "spp") {
            const int n = jf.integer(v, at, 1, 1024);
            if ((n & (n - 1)) != 0) {
                jf.fail(at, "must be a power of two (got " + std::to_string(n) + ")");
            }
        } else if (k == "truth") {
            (void)jf.boolean(v, at);
        } else if (k == "regions") {
            (void)jf.integer(v, at, 1, 4096);
        } else if (k == "test") {
            checkTest(v, at);
        } else if (k == "judge") {
            checkJudge(v, at);
        } else if (k == "tags") {
            jf.array(v, at);
            for (std::size_t i = 0; i < v.size(); ++i) {
                checkName(v[i], JsonFile::index(at, i), "tag");
            }
        } else if (k == "xfail") {
            jf.checkKeys(v, at, {"reason", "hash"});
            for (const char* req : {"reason", "hash"}) {
                if (!v.contains(req)) {
                    jf.fail(at, std::string("missing required key '") + req + "'");
                }
            }
            if (jf.string(v["reason"], JsonFile::key(at, "reason")).empty()) {
                jf.fail(JsonFile::key(at, "reason"), "expected a reason, got an empty string");
            }
            const std::string h = jf.string(v["hash"], JsonFile::key(at, "hash"));
            if (h.size() != 32 || h.find_first_not_of("0123456789abcdef") != std::string::npos) {
                jf.fail(JsonFile::key(at, "hash"),
                        "expected the 32 lower-case hex digits of `sandref suite hash`");
            }
        }
    }

    void checkId(const Json& v, const std::string& at) const { checkName(v, at, "case id"); }

    void checkName(const Json& v, const std::string& at, const char* what) const {
        const std::string s = jf.string(v, at);
        if (s.empty() || s.find_first_of(" \t\n\r/\\\"'#") != std::string::npos) {
            jf.fail(at, std::string("a ") + what +
                            " must be non-empty, without spaces, quotes, '/', '\\' or '#' (got '" +
                            s + "')");
        }
    }

    std::pair<int, int> parseSize(const Json& v, const std::string& at) const {
        const std::string s = jf.string(v, at);
        const auto x = s.find('x');
        int w = 0, h = 0;
        const auto number = [](const std::string& t, int& n) {
            if (t.empty() || t.size() > 5 ||
                t.find_first_not_of("0123456789") != std::string::npos) {
                return false;
            }
            n = std::stoi(t);
            return n >= 1 && n <= 16384;
        };
        if (x == std::string::npos || !number(s.substr(0, x), w) || !number(s.substr(x + 1), h)) {
            jf.fail(at, "expected \"WIDTHxHEIGHT\" with each in [1, 16384], got '" + s + "'");
        }
        return {w, h};
    }

    void checkTest(const Json& v, const std::string& at) const {
        jf.checkKeys(v, at, {"path", "command", "shell", "timeout"});
        const bool path = v.contains("path"), command = v.contains("command");
        if (path == command) {
            jf.fail(at, "expected exactly one of 'path' (a file pattern) and 'command' (a command "
                        "template)");
        }
        const std::string key = path ? "path" : "command";
        const std::string text = jf.string(v[key], JsonFile::key(at, key));
        if (text.empty()) {
            jf.fail(JsonFile::key(at, key), "expected a non-empty string");
        }
        // Every {name} must be one the task expands (suite_task.cpp).
        const std::vector<std::string_view> names =
            path ? std::vector<std::string_view>{"case", "scene"}
                 : std::vector<std::string_view>{"scene", "args", "out", "png", "case"};
        for (std::size_t i = text.find('{'); i != std::string::npos; i = text.find('{', i + 1)) {
            const std::size_t close = text.find('}', i);
            const std::string name =
                close == std::string::npos ? "" : text.substr(i + 1, close - i - 1);
            if (std::find(names.begin(), names.end(), name) == names.end()) {
                std::string list;
                for (std::string_view n : names) {
                    list += (list.empty() ? "{" : ", {") + std::string(n) + "}";
                }
                jf.fail(JsonFile::key(at, key), "unknown placeholder '{" + name +
                                                    (close == std::string::npos ? "" : "}") +
                                                    "' (valid: " + list + ")");
            }
        }
        if (command) {
            try {
                (void)splitCommand(v["command"].get<std::string>());
            } catch (const InputError& e) {
                jf.fail(JsonFile::key(at, "command"), e.what());
            }
        }
        if (v.contains("shell")) {
            if (path) {
                jf.fail(JsonFile::key(at, "shell"), "only a 'command' runs in a shell");
            }
            (void)jf.boolean(v["shell"], JsonFile::key(at, "shell"));
        }
        if (v.contains("timeout")) {
            (void)jf.number(v["timeout"], JsonFile::key(at, "timeout"), 0.001, 86400.0);
        }
    }

    void checkJudge(const Json& v, const std::string& at) const {
        jf.checkKeys(v, at, {"profile", "tolerances", "default", "layers", "compare"});
        if (v.contains("profile")) {
            const std::string p = jf.string(v["profile"], JsonFile::key(at, "profile"));
            if (p.empty()) {
                jf.fail(JsonFile::key(at, "profile"), "expected a profile name or file");
            }
        }
        if (v.contains("tolerances")) {
            const std::string t = jf.string(v["tolerances"], JsonFile::key(at, "tolerances"));
            std::error_code ec;
            if (!fs::is_regular_file(dir / t, ec)) {
                jf.fail(JsonFile::key(at, "tolerances"), "cannot read '" + t + "'");
            }
        }
        // Inline thresholds: the tolerance file's vocabulary, read by its own reader; its
        // message "<file>: <where>: <what>" becomes ours at the line of <where>.
        const auto patch = [&](const Json& p, const std::string& where) {
            try {
                (void)compare::readThresholdPatch("\x01", where, nlohmann::json::parse(p.dump()),
                                                  {});
            } catch (const InputError& e) {
                const std::string m = e.what();
                const std::string rest = m.substr(std::min<std::size_t>(m.size(), 3));
                const auto colon = rest.find(": ");
                if (m.rfind("\x01: ", 0) != 0 || colon == std::string::npos) {
                    jf.fail(where, m);
                }
                jf.fail(rest.substr(0, colon), rest.substr(colon + 2));
            }
        };
        if (v.contains("default")) {
            patch(v["default"], JsonFile::key(at, "default"));
        }
        if (v.contains("layers")) {
            const std::string la = JsonFile::key(at, "layers");
            jf.object(v["layers"], la);
            for (const auto& l : v["layers"].items()) {
                patch(l.value(), JsonFile::key(la, l.key()));
            }
        }
        if (v.contains("compare")) {
            const std::string ca = JsonFile::key(at, "compare");
            jf.array(v["compare"], ca);
            for (std::size_t i = 0; i < v["compare"].size(); ++i) {
                (void)jf.string(v["compare"][i], JsonFile::index(ca, i));
            }
        }
    }

    // Paths of a fragment made absolute now, while the fragment's origin is known.
    Json resolved(Json j) const {
        if (j.contains("scene")) {
            std::string s = j["scene"].get<std::string>();
            const bool named =
                s.find('/') == std::string::npos && fs::path(s).extension() != ".json";
            j["scene"] =
                ((named ? sceneDir : dir) / (named ? s + ".json" : s)).lexically_normal().string();
        }
        if (j.contains("test") && j["test"].contains("path")) {
            j["test"]["path"] = (dir / j["test"]["path"].get<std::string>()).string();
        }
        if (j.contains("judge")) {
            Json& jd = j["judge"];
            if (jd.contains("tolerances")) {
                jd["tolerances"] = (dir / jd["tolerances"].get<std::string>()).string();
            }
            if (jd.contains("profile")) {
                const std::string p = jd["profile"].get<std::string>();
                if (p.find('/') != std::string::npos || fs::path(p).extension() == ".json") {
                    jd["profile"] = (dir / p).string();
                }
            }
        }
        return j;
    }
};

// `over` merged onto `base`: objects ("set", "test", "judge" and within them) key by key, tags
// joined (each once), everything else replaced.
void mergeInto(Json& base, const Json& over, bool top = true) {
    for (const auto& item : over.items()) {
        const std::string& k = item.key();
        if (JsonFile::isComment(k)) {
            continue;
        }
        Json& b = base[k];
        if (top && k == "tags") {
            if (!b.is_array()) {
                b = Json::array();
            }
            for (const Json& t : item.value()) {
                if (std::find(b.begin(), b.end(), t) == b.end()) {
                    b.push_back(t);
                }
            }
        } else if (item.value().is_object() && b.is_object() && k != "xfail") {
            mergeInto(b, item.value(), false);
        } else {
            b = item.value();
        }
    }
}

// The case of a merged fragment; `at` names where it was made for the errors only a whole
// case can have.
Case buildCase(const JsonFile& jf, const Json& j, const std::string& at) {
    Case c;
    c.id = j.at("id").get<std::string>();
    for (const char* req : {"scene", "test"}) {
        if (!j.contains(req)) {
            jf.fail(at, "case '" + c.id + "' has no '" + req + "' (give it there or in defaults)");
        }
    }
    return caseFromJson(j);
}

} // namespace

Suite readSuite(const std::string& path) {
    const JsonFile jf = JsonFile::load(path, kMaxSuiteBytes);
    const Json& root = jf.root();
    jf.checkKeys(root, "",
                 {"format", "version", "description", "scenes", "defaults", "cases", "matrix"});
    if (!root.contains("format") || root["format"] != "sandref-suite") {
        jf.fail(root.contains("format") ? "format" : "", root.contains("format")
                                                             ? "must be \"sandref-suite\""
                                                             : "missing required key 'format'");
    }
    if (!root.contains("version")) {
        jf.fail("", "missing required key 'version'");
    }
    if (jf.integer(root["version"], "version", 0, 1 << 30) != 1) {
        jf.fail("version",
                "unsupported version " + root["version"].dump() + " (this build reads version 1)");
    }
    Reader r(jf);
    Suite s;
    s.file = fs::absolute(path).string();
    if (root.contains("description")) {
        s.description = jf.string(root["description"], "description");
    }
    r.sceneDir = r.dir;
    if (root.contains("scenes")) {
        r.sceneDir = (r.dir / jf.string(root["scenes"], "scenes")).lexically_normal();
    }
    Json defaults = Json::object();
    if (root.contains("defaults")) {
        r.checkFragment(root["defaults"], "defaults", false);
        defaults = r.resolved(root["defaults"]);
    }
    if (!root.contains("cases") && !root.contains("matrix")) {
        jf.fail("", "expected 'cases', 'matrix' or both");
    }
    std::map<std::string, std::string> seen; // id -> where it was made
    const auto add = [&](Json j, const std::string& at) {
        const std::string id = j["id"].get<std::string>();
        const auto [it, fresh] = seen.emplace(id, at);
        if (!fresh) {
            jf.fail(at, "duplicate case id '" + id + "' (also made by " + it->second + ", line " +
                            std::to_string(jf.lineOf(it->second)) + ")");
        }
        s.cases.push_back(buildCase(jf, j, at));
    };
    if (root.contains("cases")) {
        const Json& cases = jf.array(root["cases"], "cases");
        for (std::size_t i = 0; i < cases.size(); ++i) {
            const std::string at = JsonFile::index("cases", i);
            jf.object(cases[i], at);
            r.checkFragment(cases[i], at, true);
            if (!cases[i].contains("id")) {
                jf.fail(at, "missing required key 'id'");
            }
            Json j = defaults;
            mergeInto(j, r.resolved(cases[i]));
            add(j, at);
        }
    }
    if (root.contains("matrix")) {
        const Json& ms = jf.array(root["matrix"], "matrix");
        for (std::size_t m = 0; m < ms.size(); ++m) {
            const std::string at = JsonFile::index("matrix", m);
            const Json& mx = ms[m];
            std::vector<std::string_view> keys(kCaseKeys.begin() + 1, kCaseKeys.end());
            keys.insert(keys.end(), {"id", "axes", "exclude"});
            jf.checkKeys(mx, at, keys);
            Json base = Json::object();
            for (const auto& item : mx.items()) {
                if (item.key() != "id" && item.key() != "axes" && item.key() != "exclude") {
                    base[item.key()] = item.value();
                }
            }
            r.checkFragment(base, at, false);
            if (!mx.contains("axes")) {
                jf.fail(at, "missing required key 'axes'");
            }
            const std::string axAt = JsonFile::key(at, "axes");
            const Json& axes = jf.object(mx["axes"], axAt);
            // Each axis: an array of names (a case key's values: scene names, sizes, ...) or
            // an object of named values, each a fragment of case keys.
            struct Axis {
                std::string name;
                std::vector<std::pair<std::string, Json>> values;
            };
            std::vector<Axis> list;
            for (const auto& a : axes.items()) {
                if (JsonFile::isComment(a.key())) {
                    continue;
                }
                Axis axis{a.key(), {}};
                const std::string aAt = JsonFile::key(axAt, a.key());
                const Json& v = a.value();
                if (v.is_array()) {
                    if (std::find(kCaseKeys.begin() + 1, kCaseKeys.end(), a.key()) ==
                        kCaseKeys.end()) {
                        jf.fail(aAt, "an axis given as an array of values must be named after a "
                                     "case key (scene, size, sampling, ...)" +
                                         JsonFile::suggest(
                                             a.key(), {kCaseKeys.begin() + 1, kCaseKeys.end()}));
                    }
                    for (std::size_t i = 0; i < v.size(); ++i) {
                        const std::string vAt = JsonFile::index(aAt, i);
                        r.checkName(v[i], vAt, "matrix value");
                        r.checkValue(a.key(), v[i], vAt);
                        Json frag = {{a.key(), v[i]}};
                        axis.values.emplace_back(v[i].get<std::string>(), r.resolved(frag));
                    }
                } else if (v.is_object()) {
                    for (const auto& val : v.items()) {
                        if (JsonFile::isComment(val.key())) {
                            continue;
                        }
                        const std::string vAt = JsonFile::key(aAt, val.key());
                        r.checkName(Json(val.key()), vAt, "matrix value");
                        r.checkFragment(val.value(), vAt, false);
                        axis.values.emplace_back(val.key(), r.resolved(val.value()));
                    }
                } else {
                    jf.fail(aAt, std::string("expected an array of values or an object of named "
                                             "values, got ") +
                                     JsonFile::typeName(v));
                }
                if (axis.values.empty()) {
                    jf.fail(aAt, "an axis needs at least one value");
                }
                list.push_back(std::move(axis));
            }
            if (list.empty()) {
                jf.fail(axAt, "a matrix needs at least one axis");
            }
            std::string idPattern;
            if (mx.contains("id")) {
                idPattern = jf.string(mx["id"], JsonFile::key(at, "id"));
            } else {
                for (const Axis& a : list) {
                    idPattern += (idPattern.empty() ? "{" : "-{") + a.name + "}";
                }
            }
            // Exclusions: objects of axis -> value (or values); a combination matching every
            // key of one of them is left out.
            std::vector<std::map<std::string, std::set<std::string>>> excludes;
            if (mx.contains("exclude")) {
                const std::string exAt = JsonFile::key(at, "exclude");
                const Json& ex = jf.array(mx["exclude"], exAt);
                for (std::size_t i = 0; i < ex.size(); ++i) {
                    const std::string eAt = JsonFile::index(exAt, i);
                    jf.object(ex[i], eAt);
                    std::map<std::string, std::set<std::string>> rule;
                    for (const auto& e : ex[i].items()) {
                        const std::string kAt = JsonFile::key(eAt, e.key());
                        const auto axis =
                            std::find_if(list.begin(), list.end(),
                                         [&](const Axis& a) { return a.name == e.key(); });
                        if (axis == list.end()) {
                            std::vector<std::string_view> names;
                            for (const Axis& a : list) {
                                names.push_back(a.name);
                            }
                            jf.fail(kAt, "unknown axis" + JsonFile::suggest(e.key(), names));
                        }
                        const Json vals =
                            e.value().is_array() ? e.value() : Json::array({e.value()});
                        for (std::size_t k = 0; k < vals.size(); ++k) {
                            const std::string name = jf.string(vals[k], kAt);
                            if (std::none_of(axis->values.begin(), axis->values.end(),
                                             [&](const auto& p) { return p.first == name; })) {
                                jf.fail(kAt, "axis '" + e.key() + "' has no value '" + name + "'");
                            }
                            rule[e.key()].insert(name);
                        }
                    }
                    excludes.push_back(std::move(rule));
                }
            }
            // Every combination, the first axis varying slowest.
            std::vector<std::size_t> pick(list.size(), 0);
            Json resolvedBase = r.resolved(base);
            for (;;) {
                std::map<std::string, std::string> chosen;
                Json j = defaults;
                mergeInto(j, resolvedBase);
                for (std::size_t a = 0; a < list.size(); ++a) {
                    chosen[list[a].name] = list[a].values[pick[a]].first;
                    mergeInto(j, list[a].values[pick[a]].second);
                }
                const bool excluded =
                    std::any_of(excludes.begin(), excludes.end(), [&](const auto& rule) {
                        return std::all_of(rule.begin(), rule.end(), [&](const auto& kv) {
                            return kv.second.count(chosen[kv.first]) > 0;
                        });
                    });
                if (!excluded) {
                    std::string id;
                    for (std::size_t i = 0; i < idPattern.size(); ++i) {
                        if (idPattern[i] == '{') {
                            const auto close = idPattern.find('}', i);
                            const std::string name = close == std::string::npos
                                                         ? ""
                                                         : idPattern.substr(i + 1, close - i - 1);
                            if (close == std::string::npos || chosen.count(name) == 0) {
                                jf.fail(JsonFile::key(at, "id"),
                                        "'{" + name + "}' names no axis of this matrix");
                            }
                            id += chosen[name];
                            i = close;
                        } else {
                            id += idPattern[i];
                        }
                    }
                    r.checkId(Json(id), JsonFile::key(at, "id"));
                    j["id"] = id;
                    add(j, at);
                }
                std::size_t a = list.size();
                while (a > 0 && ++pick[a - 1] == list[a - 1].values.size()) {
                    pick[--a] = 0;
                }
                if (a == 0) {
                    break;
                }
            }
        }
    }
    return s;
}

} // namespace sandref::cli::suite

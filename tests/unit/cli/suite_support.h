// What the `sandref suite` tests share (test_cli_suite.cpp, test_cli_suite_dist.cpp): suite
// files of 64x36 cases on the shipped scenes, the plan and run command lines, and readers of
// the results, the manifest and the output folder.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "support/cli.h"

namespace sandref::test::suitefiles {

namespace fs = std::filesystem;
using Json = nlohmann::json;

inline const std::string kCli = SANDREF_CLI;
inline const std::string kScenes = kSource + "/scenes";

inline void writeText(const fs::path& p, const std::string& text) {
    std::ofstream(p, std::ios::binary) << text;
}

inline Json readJson(const fs::path& p) {
    return Json::parse(slurp(p));
}

// A suite file in `dir`: the given cases and matrices after a header whose scenes are the
// shipped ones.
inline fs::path suiteFile(const fs::path& dir, const std::string& body,
                          const std::string& name = "s.json") {
    const fs::path p = dir / name;
    writeText(p, "{\n\"format\": \"sandref-suite\",\n\"version\": 1,\n\"scenes\": \"" + kScenes +
                     "\",\n" + body + "\n}\n");
    return p;
}

// The test command that renders the case again with sandref (bit-identical: PASS), `extra`
// options added (a term changed: FAIL).
inline std::string sandrefTest(const std::string& extra = "") {
    return "{\"command\": \"" + kCli + " render {scene} {args} -o {out} -q" + extra + "\"}";
}

inline std::string planCmd(const fs::path& suite, const fs::path& d,
                           const std::string& extra = "") {
    return "suite plan " + suite.string() + " --out " + (d / "out").string() + " --cache " +
           (d / "cache").string() + " " + extra;
}

// `suite run` into `d`/out, with the cache `cache` (default: `d`/cache).
inline std::string runCmd(const fs::path& suite, const fs::path& d, const std::string& extra = "",
                          const fs::path& cache = {}) {
    return "suite run " + suite.string() + " --out " + (d / "out").string() + " --cache " +
           (cache.empty() ? d / "cache" : cache).string() + " " + extra;
}

inline std::vector<Json> manifest(const fs::path& out) {
    std::vector<Json> lines;
    std::ifstream f(out / "manifest.jsonl");
    std::string l;
    while (std::getline(f, l)) {
        lines.push_back(Json::parse(l));
    }
    return lines;
}

inline const Json& caseOf(const Json& results, const std::string& id) {
    for (const Json& c : results.at("cases")) {
        if (c.at("id") == id) {
            return c;
        }
    }
    FAIL("no case " << id);
    return results;
}

inline int countIf(const Json& results, const char* key) {
    int n = 0;
    for (const Json& c : results.at("cases")) {
        n += c.value(key, false) ? 1 : 0;
    }
    return n;
}

// Files in `dir` (recursively) that look like OutputSet temporaries (".<stem>.tmp<PID>-<n><ext>"
// or ".bak..."): any hidden file with ".tmp" or ".bak" in its name, a wider net than the names
// the suite sweeps. (Plain scanning: <regex> trips a false -Wmaybe-uninitialized in GCC 12's
// sanitizer build.)
inline std::size_t temporaries(const fs::path& dir) {
    std::size_t n = 0;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
        const std::string name = e.path().filename().string();
        const bool temp =
            name.size() > 1 && name[0] == '.' &&
            (name.find(".tmp") != std::string::npos || name.find(".bak") != std::string::npos);
        n += temp ? 1u : 0u;
    }
    return n;
}

// `text` with every `from` replaced by `to`.
inline std::string replaceAll(std::string text, const std::string& from, const std::string& to) {
    for (std::size_t p = text.find(from); p != std::string::npos;
         p = text.find(from, p + to.size())) {
        text.replace(p, from.size(), to);
    }
    return text;
}

inline std::string passCase(const std::string& id, const std::string& scene = "dunes") {
    return "{\"id\": \"" + id + "\", \"scene\": \"" + scene +
           "\", \"size\": \"64x36\", \"test\": " + sandrefTest() + "}";
}

} // namespace sandref::test::suitefiles

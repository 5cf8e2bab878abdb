// `sandref suite merge` (docs/suites.md): assembles every split reference from its regions,
// judges those cases, and writes results.json and junit.xml from the done-markers.
#include <filesystem>
#include <map>

#include "cli_common.h"
#include "sandref/compare/report_html.h"
#include "sandref/core/error.h"
#include "sandref/core/output_files.h"
#include "suite.h"
#include "suite_internal.h"

namespace sandref::cli::suite {

namespace fs = std::filesystem;

namespace {

// Assembles and judges a split case whose task left it AWAITING_MERGE; updates its marker.
void finishSplit(const Task& t, const std::vector<Task>& tasks, Json& m) {
    const std::string key = t.key;
    const std::string ref = referencePath(t.cache, key);
    std::error_code ec;
    try {
        if (!fs::is_regular_file(ref, ec)) {
            std::vector<std::string> parts;
            for (const Task& r : tasks) {
                if (r.kind == "region" && r.c.id == t.c.id) {
                    const std::string p = partPath(t.cache, key, r.part, r.parts);
                    if (fs::is_regular_file(p, ec)) {
                        parts.push_back(p);
                    }
                }
            }
            fs::create_directories(t.cache + "/refs", ec);
            mergeRegionFiles(parts, ref, fs::path(ref).replace_extension(".png").string());
        }
        double diffS = 0.0, hashS = 0.0;
        judgeCase(t, ref, m["test_image"].get<std::string>(), m, diffS, hashS);
        if (referenceMachine(t.cache, key).empty()) {
            writeReferenceMeta(t.cache, key, m.value("renderKey", ""), 0.0,
                               m["hashes"]["reference"].get<std::string>());
        }
        m["timings"]["diff_s"] = diffS;
        m["timings"]["hash_s"] = hashS;
        m["reference_machine"] = referenceMachine(t.cache, key);
    } catch (const std::exception& e) {
        m["status"] = kError;
        m["reasons"].push_back(std::string("merging the reference's regions: ") + e.what());
    }
    m.erase("split");
    writeAtomically(markerPath(t.out, t.index), m.dump(2) + "\n", "done-marker", false);
}

std::string junit(const Json& results) {
    const Json& cases = results["cases"];
    const Json& n = results["counts"];
    std::string x = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
    x += "<testsuites>\n<testsuite name=\"sandref suite\" tests=\"" + std::to_string(cases.size()) +
         "\" failures=\"" + std::to_string(n[kFail].get<int>()) + "\" errors=\"" +
         std::to_string(n[kError].get<int>()) + "\" skipped=\"" +
         std::to_string(n[kXfail].get<int>()) + "\">\n";
    for (const Json& c : cases) {
        const std::string status = c["status"].get<std::string>();
        std::string why;
        for (const Json& r : c.value("reasons", Json::array())) {
            why += (why.empty() ? "" : "\n") + r.get<std::string>();
        }
        x += "  <testcase classname=\"suite\" name=\"" +
             compare::xmlEscape(c["id"].get<std::string>()) + "\" time=\"" +
             formatSeconds(c["timings"].value("total_s", 0.0)) + "\">";
        const std::string msg = compare::xmlEscape(why.substr(0, why.find('\n')));
        if (status == kFail) {
            x += "\n    <failure message=\"" + msg + "\">" + compare::xmlEscape(why) +
                 "</failure>\n  ";
        } else if (status == kError) {
            x += "\n    <error message=\"" + msg + "\">" + compare::xmlEscape(why) + "</error>\n  ";
        } else if (status == kXfail) {
            x += "\n    <skipped message=\"" + msg + "\"/>\n  ";
        }
        x += "</testcase>\n";
    }
    x += "</testsuite>\n</testsuites>\n";
    return x;
}

} // namespace

int merge(const std::string& outArg, const std::map<int, Json>* fresh) {
    std::error_code ec;
    const std::string out = fs::canonical(outArg, ec).string();
    if (ec) {
        throw InputError(outArg + ": no such output folder (run suite plan first)");
    }
    const std::vector<Task> tasks = readManifest(out + "/manifest.jsonl");
    sweepTemporaries(out);
    if (!tasks.empty()) {
        sweepTemporaries(tasks.front().cache);
    }
    Json results = Json::object();
    Json cases = Json::array();
    Json missing = Json::array();
    std::map<std::string, int> counts{{kPass, 0}, {kFail, 0}, {kXfail, 0}, {kError, 0}};
    for (const Task& t : tasks) {
        std::optional<Json> marker;
        if (fresh != nullptr && fresh->contains(t.index)) {
            marker = fresh->at(t.index);
        } else {
            marker = doneMarker(t);
        }
        if (!marker) {
            missing.push_back({{"index", t.index}, {"id", t.id}, {"kind", t.kind}});
            continue;
        }
        if (t.kind != "case") {
            continue;
        }
        Json& m = *marker;
        if (m.value("status", "") == kAwaitingMerge) {
            finishSplit(t, tasks, m);
        }
        counts[m["status"].get<std::string>()] += 1;
        cases.push_back(std::move(m));
    }
    for (const Json& mi : missing) {
        if (mi["kind"] == "case") {
            Json m = {{"index", mi["index"]},
                      {"id", mi["id"]},
                      {"kind", "case"},
                      {"status", kError},
                      {"reasons", {"the task has no done-marker (it did not finish)"}},
                      {"timings", Json::object()}};
            counts[kError] += 1;
            cases.push_back(m);
        }
    }
    const int exitStatus = !missing.empty() || counts[kError] > 0 ? kCouldNotRun
                           : counts[kFail] > 0                    ? kCaseFailed
                                                                  : kAllPass;
    results["format"] = "sandref-suite-results";
    results["version"] = 1;
    results["sandref"] = SANDREF_VERSION;
    results["suite"] = tasks.empty() ? "" : tasks.front().suite;
    results["manifest"] = out + "/manifest.jsonl";
    results["exit"] = exitStatus;
    Json cj = Json::object();
    for (const char* k : {kPass, kFail, kXfail, kError}) {
        cj[k] = counts[k];
    }
    cj["total"] = cases.size();
    results["counts"] = cj;
    results["missing_markers"] = missing;
    results["cases"] = cases;
    OutputSet set;
    writeFileChecked(set.add(out + "/results.json"), results.dump(2) + "\n", "results");
    writeFileChecked(set.add(out + "/junit.xml"), junit(results), "JUnit report");
    set.commit();
    return exitStatus;
}

} // namespace sandref::cli::suite

// `sandref suite report` (docs/suites.md, "The report"): report.html, one self-contained page
// that lists every case (its verdict, reasons, hashes, timings and machine) and links the case's
// own page, the diff report of `sandref diff --html`; and, per renderKey, whether every machine
// and SIMD target that rendered that reference produced the same pixel hash.
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>

#include "sandref/compare/report_html.h"
#include "sandref/core/error.h"
#include "suite.h"
#include "suite_internal.h"

namespace sandref::cli::suite {

namespace fs = std::filesystem;

namespace {

using compare::xmlEscape;

std::string cell(const std::string& s) {
    return "<td>" + xmlEscape(s) + "</td>";
}

std::string shortHash(const Json& m, const char* k) {
    if (!m.contains("hashes") || !m["hashes"].contains(k)) {
        return "";
    }
    return m["hashes"][k].get<std::string>().substr(0, 12);
}

Json readResults(const std::string& dir) {
    const std::string p = dir + "/results.json";
    try {
        return Json::parse(readText(p));
    } catch (const nlohmann::json::exception& e) {
        throw InputError(p + ": not a results file: " + e.what());
    }
}

} // namespace

void report(const std::string& out, const std::vector<std::string>& others) {
    const Json results = readResults(out);
    const Json& n = results["counts"];
    std::string h =
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
        "<title>sandref suite report</title><style>"
        "body{font:14px/1.4 system-ui,sans-serif;margin:1.5em;color:#222}"
        "table{border-collapse:collapse;margin:.5em 0 1.5em}"
        "td,th{border:1px solid #ccc;padding:3px 8px;text-align:left;vertical-align:top}"
        "th{background:#f0f0f0}code,.h{font-family:monospace}"
        ".PASS{background:#d8f5d8}.FAIL{background:#f8d0d0}.XFAIL{background:#f5ecc8}"
        ".ERROR{background:#f0c0f0}.same{background:#d8f5d8}.differ{background:#f8d0d0}"
        "</style></head><body>\n<h1>sandref suite report</h1>\n";
    const std::string suiteFile = results.value("suite", "");
    h += "<p>Suite <code title=\"" + xmlEscape(suiteFile) + "\">" +
         xmlEscape(fs::path(suiteFile).filename().string()) + "</code>, sandref " +
         xmlEscape(results.value("sandref", "")) + ". Exit status <b>" +
         std::to_string(results.value("exit", 2)) + "</b>.</p>\n<p>";
    for (const char* k : {kPass, kFail, kXfail, kError}) {
        h += "<span class=\"" + std::string(k) + "\">&nbsp;" + k + " " +
             std::to_string(n.value(k, 0)) + "&nbsp;</span> ";
    }
    h += " of " + std::to_string(n.value("total", 0)) + " cases</p>\n";
    if (!results["missing_markers"].empty()) {
        h += "<p class=\"ERROR\">Tasks without a done-marker:";
        for (const Json& m : results["missing_markers"]) {
            h += " " + xmlEscape(m["id"].get<std::string>());
        }
        h += "</p>\n";
    }
    h += "<h2>Cases</h2>\n<table><tr><th>case</th><th>verdict</th><th>why</th><th>tags</th>"
         "<th>reference</th><th>test</th><th>render s</th><th>test s</th><th>diff s</th>"
         "<th>suite s</th><th>machine</th></tr>\n";
    for (const Json& c : results["cases"]) {
        const std::string st = c.value("status", kError);
        std::string id = xmlEscape(c.value("id", ""));
        if (c.contains("page")) {
            id = "<a href=\"" + xmlEscape(c["page"].get<std::string>()) + "\">" + id + "</a>";
        }
        std::string why;
        for (const char* k : {"reasons", "notes"}) {
            for (const Json& r : c.value(k, Json::array())) {
                why += (why.empty() ? "" : "<br>") + xmlEscape(r.get<std::string>());
            }
        }
        std::string tags;
        for (const Json& t : c.value("tags", Json::array())) {
            tags += (tags.empty() ? "" : " ") + t.get<std::string>();
        }
        const Json tm = c.value("timings", Json::object());
        const auto sec = [&](const char* k) {
            char buf[32] = "";
            if (tm.contains(k)) {
                std::snprintf(buf, sizeof buf, "%.3f", tm[k].get<double>());
            }
            return "<td>" + std::string(buf) + "</td>";
        };
        const std::string cached = c.value("cached", false) ? " (cached)" : "";
        h += "<tr><td>" + id + "</td><td class=\"" + st + "\">" + st + "</td><td>" + why + "</td>" +
             cell(tags) + "<td class=\"h\">" + shortHash(c, "reference") + xmlEscape(cached) +
             "</td><td class=\"h\">" + shortHash(c, "test") + "</td>" + sec("render_s") +
             sec("test_s") + sec("diff_s") + sec("suite_s") +
             cell(c.value("host", "") + " " + c.value("simd", "")) + "</tr>\n";
    }
    h += "</table>\n";
    // Per renderKey: the pixel hash of the reference each machine / target made.
    struct Seen {
        std::set<std::string> hashes;
        std::vector<std::array<std::string, 5>> rows; // run, host, cpu, simd, hash
    };
    std::map<std::string, Seen> byKey;
    std::vector<std::pair<std::string, Json>> runs{{"this run", results}};
    for (const std::string& o : others) {
        runs.emplace_back(o, readResults(o));
    }
    for (const auto& [dir, r] : runs) {
        std::set<std::string> once; // a reference shared by cases counts once per run
        for (const Json& c : r["cases"]) {
            if (!c.contains("renderKey") || !c.contains("reference_machine") ||
                !c["reference_machine"].contains("hash")) {
                continue;
            }
            const Json& rm = c["reference_machine"];
            const std::string key = c["renderKey"].get<std::string>();
            if (!once.insert(key + rm.value("host", "") + rm.value("simd", "")).second) {
                continue;
            }
            Seen& s = byKey[key];
            s.hashes.insert(rm["hash"].get<std::string>());
            s.rows.push_back({dir, rm.value("host", ""), rm.value("cpu", ""), rm.value("simd", ""),
                              rm["hash"].get<std::string>()});
        }
    }
    h += "<h2>References across machines</h2>\n<p>Every reference's pixel hash, per machine and "
         "SIMD target that rendered it" +
         std::string(others.empty()
                         ? " in this run"
                         : " in this run and " + std::to_string(others.size()) + " other") +
         ". Same: every one produced identical pixels.</p>\n<table><tr><th>renderKey</th>"
         "<th>same</th><th>run</th><th>host</th><th>CPU</th><th>SIMD</th><th>pixel hash</th>"
         "</tr>\n";
    for (const auto& [key, s] : byKey) {
        const bool same = s.hashes.size() == 1;
        for (std::size_t i = 0; i < s.rows.size(); ++i) {
            h += "<tr>";
            if (i == 0) {
                const std::string span = std::to_string(s.rows.size());
                h += "<td class=\"h\" rowspan=\"" + span + "\">" + key.substr(0, 16) +
                     "</td><td rowspan=\"" + span + "\" class=\"" +
                     (same ? "same\">yes" : "differ\">no") + " (" + std::to_string(s.rows.size()) +
                     ")</td>";
            }
            const auto& row = s.rows[i];
            h += cell(row[0]) + cell(row[1]) + cell(row[2]) + cell(row[3]) + "<td class=\"h\">" +
                 row[4].substr(0, 16) + "</td></tr>\n";
        }
    }
    h += "</table>\n</body></html>\n";
    writeAtomically(out + "/report.html", h, "suite report");
}

} // namespace sandref::cli::suite

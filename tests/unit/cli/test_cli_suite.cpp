// `sandref suite` (docs/suites.md): the suite file's errors, matrix expansion, the reference
// cache, verdicts (PASS, FAIL, XFAIL, ERROR) and exit statuses, done-markers, the manifest's line
// format and the Slurm scripts, on 64x36 frames whose test images sandref itself renders.
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include <unistd.h>
#include <xxhash.h>

#include "support/cli.h"

namespace fs = std::filesystem;
using namespace sandref::test;
using Catch::Matchers::Contains;
using Json = nlohmann::json;

namespace {

const std::string kCli = SANDREF_CLI;
const std::string kScenes = kSource + "/scenes";

void writeText(const fs::path& p, const std::string& text) {
    std::ofstream(p, std::ios::binary) << text;
}

Json readJson(const fs::path& p) {
    return Json::parse(slurp(p));
}

// A suite file in `dir`: the given cases and matrices after a header whose scenes are the
// shipped ones.
fs::path suiteFile(const fs::path& dir, const std::string& body,
                   const std::string& name = "s.json") {
    const fs::path p = dir / name;
    writeText(p, "{\n\"format\": \"sandref-suite\",\n\"version\": 1,\n\"scenes\": \"" + kScenes +
                     "\",\n" + body + "\n}\n");
    return p;
}

// The test command that renders the case again with sandref (bit-identical: PASS), `extra`
// options added (a term changed: FAIL).
std::string sandrefTest(const std::string& extra = "") {
    return "{\"command\": \"" + kCli + " render {scene} {args} -o {out} -q" + extra + "\"}";
}

std::string planCmd(const fs::path& suite, const fs::path& d, const std::string& extra = "") {
    return "suite plan " + suite.string() + " --out " + (d / "out").string() + " --cache " +
           (d / "cache").string() + " " + extra;
}

// `suite run` into `d`/out, with the cache `cache` (default: `d`/cache).
std::string runCmd(const fs::path& suite, const fs::path& d, const std::string& extra = "",
                   const fs::path& cache = {}) {
    return "suite run " + suite.string() + " --out " + (d / "out").string() + " --cache " +
           (cache.empty() ? d / "cache" : cache).string() + " " + extra;
}

std::vector<Json> manifest(const fs::path& out) {
    std::vector<Json> lines;
    std::ifstream f(out / "manifest.jsonl");
    std::string l;
    while (std::getline(f, l)) {
        lines.push_back(Json::parse(l));
    }
    return lines;
}

const Json& caseOf(const Json& results, const std::string& id) {
    for (const Json& c : results.at("cases")) {
        if (c.at("id") == id) {
            return c;
        }
    }
    FAIL("no case " << id);
    return results;
}

int countIf(const Json& results, const char* key) {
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
std::size_t temporaries(const fs::path& dir) {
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
std::string replaceAll(std::string text, const std::string& from, const std::string& to) {
    for (std::size_t p = text.find(from); p != std::string::npos;
         p = text.find(from, p + to.size())) {
        text.replace(p, from.size(), to);
    }
    return text;
}

std::string passCase(const std::string& id, const std::string& scene = "dunes") {
    return "{\"id\": \"" + id + "\", \"scene\": \"" + scene +
           "\", \"size\": \"64x36\", \"test\": " + sandrefTest() + "}";
}

} // namespace

TEST_CASE("suite file: each error is one line naming the file, the line and the JSON path, and "
          "exit 2 with no output folder",
          "[cli][suite]") {
    const fs::path d = tempDir("suite-schema");
    struct Bad {
        std::string body, message;
    };
    const std::string t = "\"test\": {\"path\": \"x.exr\"}";
    const std::vector<Bad> bad = {
        {"\"cases\": [\n{\"id\": \"a\", \"scene\": \"dunes\", " + t + ",\n\"tag\": [\"x\"]}]",
         "7: cases[0].tag: unknown key (did you mean 'tags'?)"},
        {"\"cases\": [\n{\"id\": \"a\", \"scene\": \"dunes\", " + t +
             ",\n\"sampling\": \"trilinea\"}]",
         "7: cases[0].sampling: unknown value 'trilinea' (did you mean 'trilinear'?)"},
        {"\"matrix\": [{\"axes\": {\"scene\": [\"dunes\"],\n\"size\": [\"160x90\", \"64by36\"]}, " +
             t + "}]",
         "6: matrix[0].axes.size[1]: expected \"WIDTHxHEIGHT\" with each in [1, 16384], got "
         "'64by36'"},
        {"\"cases\": [{\"id\": \"a\", \"scene\": \"dunes\", " + t +
             "},\n{\"id\": \"a\", \"scene\": \"night\", " + t + "}]",
         "6: cases[1]: duplicate case id 'a' (also made by cases[0], line 5)"},
        {"\"cases\": [{\"id\": \"a\", \"scene\": \"dunes\", " + t +
             ",\n\"judge\": {\"layers\": {\"beauty\": {\"failpercent\": -1}}}}]",
         "6: cases[0].judge.layers.beauty.failpercent: expected a finite number >= 0"},
        {"\"cases\": [{\"id\": \"a\",\n\"scene\": \"dunes\"}]",
         "5: cases[0]: case 'a' has no 'test' (give it there or in defaults)"},
        {"\"cases\": [{\"id\": \"a\", \"scene\": \"dunes\", " + t +
             ",\n\"xfail\": {\"reason\": \"r\", \"hash\": \"abc\"}}]",
         "6: cases[0].xfail.hash: expected the 32 lower-case hex digits of `sandref suite hash`"},
        {"\"cases\": [{\"id\": \"a\", \"scene\": \"dunes\",\n\"spp\": 3, " + t + "}]",
         "6: cases[0].spp: must be a power of two (got 3)"},
        {"\"matrix\": [{\"id\": \"{scene}-{mode}\",\n\"axes\": {\"scene\": [\"dunes\"]}, " + t +
             "}]",
         "5: matrix[0].id: '{mode}' names no axis of this matrix"},
        {"\"cases\": [{\"id\": \"a\", \"scene\": \"dunes\",\n\"test\": {\"command\": \"x 'y\"}}]",
         "6: cases[0].test.command: unterminated ' quote"},
        {"\"cases\": [{\"id\": \"a\", \"scene\": \"dunes\",\n\"test\": {\"command\": \"gl "
         "{scene} -o {output}\"}}]",
         "6: cases[0].test.command: unknown placeholder '{output}' (valid: {scene}, {args}, {out}, "
         "{png}, {case})"},
        {"\"cases\": [{\"id\": \"a\", \"scene\": \"dunes\", " + t + "}\n}",
         "6:1: syntax error while parsing array - unexpected '}'; expected ']'"},
    };
    for (const Bad& b : bad) {
        INFO(b.body);
        const fs::path s = suiteFile(d, b.body);
        const Run r = run(planCmd(s, d), d);
        CHECK(r.status == 2);
        CHECK(r.err == "sandref: error: " + s.string() + ":" + b.message + "\n");
        CHECK(lines(r.err) == 1);
        CHECK(!fs::exists(d / "out"));
    }
    writeText(d / "v.json", "{\"format\": \"sandref-suite\",\n\"version\": 2, \"cases\": []}");
    const Run v = run(planCmd(d / "v.json", d), d);
    CHECK(v.status == 2);
    CHECK(v.err == "sandref: error: " + (d / "v.json").string() +
                       ":2: version: unsupported version 2 (this build reads version 1)\n");
    fs::remove_all(d);
}

TEST_CASE("suite matrix: axes expand into every combination less the exclusions, with generated "
          "ids in axis order",
          "[cli][suite]") {
    const fs::path d = tempDir("suite-matrix");
    const fs::path s = suiteFile(
        d, "\"defaults\": {\"test\": {\"path\": \"gpu/{case}.exr\"}, \"tags\": [\"all\"]},\n"
           "\"cases\": [{\"id\": \"extra\", \"scene\": \"snow\", \"size\": \"64x36\"}],\n"
           "\"matrix\": [{\"axes\": {\n"
           "  \"scene\": [\"dunes\", \"night\"],\n"
           "  \"mode\": {\"nearest\": {\"sampling\": \"nearestLod0\", \"tags\": [\"nearest\"]},\n"
           "            \"aniso\": {\"sampling\": \"aniso16\"}},\n"
           "  \"size\": {\"small\": {\"size\": \"64x36\", \"tags\": [\"small\"]},\n"
           "            \"large\": {\"size\": \"160x90\"}}},\n"
           " \"exclude\": [{\"scene\": \"night\", \"mode\": \"aniso\", \"size\": \"large\"}]}]");
    const Run r = run(planCmd(s, d), d);
    REQUIRE(r.status == 0);
    CHECK(r.out == "planned 8 tasks in " + fs::canonical(d / "out").string() + "/manifest.jsonl\n");
    const std::vector<Json> m = manifest(d / "out");
    std::vector<std::string> ids;
    for (const Json& l : m) {
        ids.push_back(l["id"]);
    }
    CHECK(ids == std::vector<std::string>{"extra", "dunes-nearest-small", "dunes-nearest-large",
                                          "dunes-aniso-small", "dunes-aniso-large",
                                          "night-nearest-small", "night-nearest-large",
                                          "night-aniso-small"});
    const Json& c = m[1]["case"];
    CHECK(c["scene"] == kScenes + "/dunes.json");
    CHECK(c["sampling"] == "nearestLod0");
    CHECK(c["size"] == "64x36");
    CHECK(c["tags"] == Json::array({"all", "nearest", "small"}));
    CHECK(c["test"]["path"] == fs::canonical(d).string() + "/gpu/{case}.exr");
    // --filter: every tag given.
    REQUIRE(run(planCmd(s, d, "--filter small --filter nearest"), d).status == 0);
    CHECK(manifest(d / "out").size() == 2);
    fs::remove_all(d);
}

TEST_CASE("suite run: verdicts PASS, FAIL and ERROR, the stderr tail of a crashing command, and "
          "the exit statuses 0, 1 and 2",
          "[cli][suite]") {
    const fs::path d = tempDir("suite-verdicts");
    const std::string crash =
        "{\"id\": \"crash\", \"scene\": \"dunes\", \"size\": \"64x36\", \"test\": {\"command\": "
        "\"echo first >&2; echo the GPU driver fell over >&2; exit 3\", \"shell\": true}}";
    const std::string slow =
        "{\"id\": \"slow\", \"scene\": \"dunes\", \"size\": \"64x36\", \"test\": {\"command\": "
        "\"sleep 30\", \"timeout\": 0.5}}";
    // Its standard error closed at once: the deadline holds without the pipe.
    const std::string closed =
        "{\"id\": \"closed\", \"scene\": \"dunes\", \"size\": \"64x36\", \"test\": {\"command\": "
        "\"exec 2>&-; sleep 30\", \"shell\": true, \"timeout\": 0.5}}";
    const std::string noScene =
        "{\"id\": \"no-scene\", \"scene\": \"nosuch\", \"size\": \"64x36\", \"test\": " +
        sandrefTest() + "}";
    const std::string noImage =
        "{\"id\": \"no-image\", \"scene\": \"dunes\", \"size\": \"64x36\", \"test\": {\"path\": "
        "\"gpu/{case}.exr\"}}";
    const std::string rim = "{\"id\": \"rim\", \"scene\": \"dunes\", \"size\": \"64x36\", "
                            "\"judge\": {\"profile\": \"full\"}, \"test\": " +
                            sandrefTest(" --set materials.sand.rim.power=5.5") + "}";
    // Only passing cases: exit 0.
    const fs::path ok = suiteFile(d, "\"cases\": [" + passCase("a") + "]", "ok.json");
    const Run r0 = run(runCmd(ok, d / "r0"), d);
    CHECK(r0.status == 0);
    CHECK(r0.out == "suite: 1 cases: 1 PASS, 0 FAIL, 0 XFAIL, 0 ERROR; " +
                        fs::canonical(d / "r0/out").string() + "/report.html\n");
    // A failing case: exit 1.
    const fs::path bad = suiteFile(d, "\"cases\": [" + passCase("a") + ", " + rim + "]", "f.json");
    const Run r1 = run(runCmd(bad, d / "r1"), d);
    CHECK(r1.status == 1);
    const Json res1 = readJson(d / "r1/out/results.json");
    CHECK(res1["counts"] ==
          Json({{"PASS", 1}, {"FAIL", 1}, {"XFAIL", 0}, {"ERROR", 0}, {"total", 2}}));
    CHECK(res1["exit"] == 1);
    const Json& rimCase = caseOf(res1, "rim");
    CHECK(rimCase["status"] == "FAIL");
    CHECK(rimCase["profile"] == "full");
    CHECK(rimCase["hashes"]["reference"] != rimCase["hashes"]["test"]);
    CHECK(caseOf(res1, "a")["hashes"]["reference"] == caseOf(res1, "a")["hashes"]["test"]);
    CHECK(fs::exists(d / "r1/out" / rimCase["page"].get<std::string>()));
    // Errors: exit 2, and every other case still runs.
    const fs::path err = suiteFile(d,
                                   "\"cases\": [" + passCase("a") + ", " + crash + ", " + slow +
                                       ", " + closed + ", " + noScene + ", " + noImage + "]",
                                   "e.json");
    const Run r2 = run(runCmd(err, d / "r2"), d);
    CHECK(r2.status == 2);
    const Json res2 = readJson(d / "r2/out/results.json");
    CHECK(res2["counts"] ==
          Json({{"PASS", 1}, {"FAIL", 0}, {"XFAIL", 0}, {"ERROR", 5}, {"total", 6}}));
    const Json& cr = caseOf(res2, "crash");
    CHECK(cr["status"] == "ERROR");
    CHECK(cr["stderr_tail"] == "first\nthe GPU driver fell over");
    CHECK(cr["reasons"][0] ==
          "test command: exited with status 3; stderr: first\nthe GPU driver fell over");
    CHECK(caseOf(res2, "slow")["reasons"][0] == "test command: timed out after 0.5 s (killed)");
    CHECK(caseOf(res2, "closed")["reasons"][0] == "test command: timed out after 0.5 s (killed)");
    const Json& ns = caseOf(res2, "no-scene");
    CHECK_THAT(ns["reasons"][0].get<std::string>(),
               Contains("reference: " + kScenes + "/nosuch.json: cannot read scene file"));
    CHECK(caseOf(res2, "no-image")["reasons"][0] ==
          "test image '" + fs::canonical(d).string() + "/gpu/no-image.exr': no such file");
    const std::string junit = slurp(d / "r2/out/junit.xml");
    CHECK_THAT(junit, Contains("<testsuite name=\"sandref suite\" tests=\"6\" failures=\"0\" "
                               "errors=\"5\" skipped=\"0\">"));
    CHECK_THAT(r2.err,
               Contains("sandref: suite: crash: ERROR: test command: exited with status 3"));
    CHECK(temporaries(d) == 0);
    fs::remove_all(d);
}

TEST_CASE("suite xfail: accepted only for the test image's hash; a changed image fails saying so",
          "[cli][suite]") {
    const fs::path d = tempDir("suite-xfail");
    const auto rimCase = [](const std::string& hash) {
        return "{\"id\": \"rim\", \"scene\": \"dunes\", \"size\": \"64x36\", \"test\": " +
               sandrefTest(" --set materials.sand.rim.power=5.5") +
               ", \"xfail\": {\"reason\": \"rim power bug #12\", \"hash\": \"" + hash + "\"}}";
    };
    const std::string other(32, 'a');
    const fs::path s1 = suiteFile(d, "\"cases\": [" + rimCase(other) + "]", "s1.json");
    const Run r1 = run(runCmd(s1, d / "r1"), d);
    CHECK(r1.status == 1);
    const Json c1 = caseOf(readJson(d / "r1/out/results.json"), "rim");
    CHECK(c1["status"] == "FAIL");
    const std::string hash = c1["hashes"]["test"];
    CHECK(c1["reasons"].back() == "the test image changed (hash " + hash +
                                      "): its expected failure (rim power bug #12) was accepted "
                                      "for hash " +
                                      other);
    // The hash `suite hash` prints is the one the marker holds.
    const Run h = run("suite hash " + c1["test_image"].get<std::string>(), d);
    CHECK(h.out == hash + "\n");
    const fs::path s2 = suiteFile(d, "\"cases\": [" + rimCase(hash) + "]", "s2.json");
    const Run r2 = run(runCmd(s2, d / "r2"), d);
    CHECK(r2.status == 0);
    const Json res2 = readJson(d / "r2/out/results.json");
    CHECK(caseOf(res2, "rim")["status"] == "XFAIL");
    CHECK(caseOf(res2, "rim")["reasons"][0] == "expected failure: rim power bug #12");
    CHECK(res2["counts"]["XFAIL"] == 1);
    CHECK_THAT(slurp(d / "r2/out/junit.xml"),
               Contains("<skipped message=\"expected failure: rim power bug #12\"/>"));
    fs::remove_all(d);
}

TEST_CASE("suite cache: a reference is rendered once per key; a hit skips the render; a changed "
          "mesh file is a miss",
          "[cli][suite]") {
    const fs::path d = tempDir("suite-cache");
    // pillar reads an OBJ mesh: a copy of the scene and mesh whose bytes the test changes.
    fs::create_directories(d / "scn/meshes");
    fs::copy_file(kScenes + "/pillar.json", d / "scn/pillar.json");
    fs::copy_file(kScenes + "/meshes/pillar.obj", d / "scn/meshes/pillar.obj");
    const std::string pillar = (d / "scn/pillar.json").string();
    const fs::path s = suiteFile(d, "\"cases\": [" + passCase("a") + ", " + passCase("b") + ", " +
                                        passCase("p", pillar) + "]");
    REQUIRE(run(runCmd(s, d / "r1", "", d / "cache"), d).status == 0);
    const Json r1 = readJson(d / "r1/out/results.json");
    CHECK(countIf(r1, "rendered") == 2); // a and b share one reference
    CHECK(caseOf(r1, "a")["cacheKey"] == caseOf(r1, "b")["cacheKey"]);
    std::size_t refs = 0;
    for (const auto& e : fs::directory_iterator(d / "cache/refs")) {
        refs += e.path().extension() == ".exr" ? 1u : 0u;
    }
    CHECK(refs == 2);
    // Another run on the same cache renders nothing.
    REQUIRE(run(runCmd(s, d / "r2", "", d / "cache"), d).status == 0);
    const Json r2 = readJson(d / "r2/out/results.json");
    CHECK(countIf(r2, "rendered") == 0);
    CHECK(countIf(r2, "cached") == 3);
    CHECK(caseOf(r2, "p")["hashes"] == caseOf(r1, "p")["hashes"]);
    // A comment added to the OBJ file: same renderKey, new cache key, rendered again.
    std::ofstream(d / "scn/meshes/pillar.obj", std::ios::app) << "# edited\n";
    REQUIRE(run(runCmd(s, d / "r3", "", d / "cache"), d).status == 0);
    const Json r3 = readJson(d / "r3/out/results.json");
    CHECK(caseOf(r3, "p")["renderKey"] == caseOf(r1, "p")["renderKey"]);
    CHECK(caseOf(r3, "p")["cacheKey"] != caseOf(r1, "p")["cacheKey"]);
    CHECK(countIf(r3, "rendered") == 1);
    fs::remove_all(d);
}

TEST_CASE("suite cache: concurrent runs on one cache agree and leave no temporary",
          "[cli][suite]") {
    const fs::path d = tempDir("suite-concurrent");
    const fs::path s = suiteFile(d, "\"cases\": [" + passCase("a") + ", " + passCase("n", "night") +
                                        ", " + passCase("s", "snow") + "]");
    fs::create_directories(d / "ra");
    fs::create_directories(d / "rb");
    Run a, b;
    std::thread ta([&] { a = run(runCmd(s, d / "ra", "--jobs 2", d / "cache"), d / "ra"); });
    b = run(runCmd(s, d / "rb", "--jobs 2", d / "cache"), d / "rb");
    ta.join();
    CHECK(a.status == 0);
    CHECK(b.status == 0);
    const Json ra = readJson(d / "ra/out/results.json"), rb = readJson(d / "rb/out/results.json");
    for (const char* id : {"a", "n", "s"}) {
        CHECK(caseOf(ra, id)["hashes"] == caseOf(rb, id)["hashes"]);
    }
    std::size_t refs = 0;
    for (const auto& e : fs::directory_iterator(d / "cache/refs")) {
        refs += e.path().extension() == ".exr" ? 1u : 0u;
    }
    CHECK(refs == 3);
    CHECK(temporaries(d) == 0);
    fs::remove_all(d);
}

TEST_CASE("suite done-markers: a rerun skips finished cases, --rerun-failed runs only the "
          "failures, and a stale temporary of a dead task is swept",
          "[cli][suite]") {
    const fs::path d = tempDir("suite-rerun");
    const std::string log = (d / "calls.log").string();
    const auto counted = [&](const std::string& id, const std::string& extra) {
        return "{\"id\": \"" + id +
               "\", \"scene\": \"dunes\", \"size\": \"64x36\", \"test\": "
               "{\"shell\": true, \"command\": \"echo " +
               id + " >> " + log + "; " + kCli + " render {scene} {args} -o {out} -q" + extra +
               "\"}}";
    };
    const fs::path s =
        suiteFile(d, "\"cases\": [" + counted("good", "") + ", " +
                         counted("bad", " --set materials.sand.rim.power=5.5") + "]");
    CHECK(run(runCmd(s, d), d).status == 1);
    CHECK(slurp(log).size() == std::string("good\nbad\n").size());
    CHECK(run(runCmd(s, d), d).status == 1); // both have markers
    CHECK(lines(slurp(log)) == 2);
    CHECK(run(runCmd(s, d, "--rerun-failed"), d).status == 1);
    CHECK(lines(slurp(log)) == 3);
    CHECK(slurp(log).substr(slurp(log).rfind('\n', slurp(log).size() - 2) + 1) == "bad\n");
    // Markers and reference records are renamed into place without fsync (docs/reliability.md):
    // one that a power failure left empty counts as absent, so only that task runs again, and
    // an empty record's hash is taken again, the same.
    const Json before = readJson(d / "out/results.json");
    writeText(d / "out/tasks/0.json", "");
    for (const auto& e : fs::directory_iterator(d / "cache/refs")) {
        if (e.path().extension() == ".json") {
            writeText(e.path(), "");
        }
    }
    CHECK(run(runCmd(s, d), d).status == 1);
    CHECK(lines(slurp(log)) == 4);
    CHECK(slurp(log).substr(slurp(log).rfind('\n', slurp(log).size() - 2) + 1) == "good\n");
    const Json after = readJson(d / "out/results.json");
    CHECK(caseOf(after, "good")["hashes"] == caseOf(before, "good")["hashes"]);
    CHECK(caseOf(after, "good")["status"] == "PASS");
    // A temporary left by a process that is gone (pid 2^22 + 1 exceeds Linux's pid_max
    // default of 2^22) is removed by the next plan; one of a live process is kept.
    writeText(d / "out/tasks/.0.tmp4194305-0.json", "{");
    const std::string live = ".0.tmp" + std::to_string(::getpid()) + "-7.json";
    writeText(d / "out/tasks" / live, "{");
    CHECK(run(planCmd(s, d), d).status == 0);
    CHECK(!fs::exists(d / "out/tasks/.0.tmp4194305-0.json"));
    CHECK(fs::exists(d / "out/tasks" / live));
    fs::remove(d / "out/tasks" / live);
    fs::remove_all(d);
}

TEST_CASE("suite task: the manifest's line format, markers, a no-op rerun, and one-line errors for "
          "a malformed manifest",
          "[cli][suite]") {
    const fs::path d = tempDir("suite-task");
    const fs::path s =
        suiteFile(d, "\"cases\": [" + passCase("a") + ", " + passCase("n", "night") + "]");
    REQUIRE(run(planCmd(s, d), d).status == 0);
    const fs::path out = fs::canonical(d / "out");
    const std::vector<Json> m = manifest(out);
    REQUIRE(m.size() == 2);
    for (std::size_t i = 0; i < m.size(); ++i) {
        CHECK(m[i]["index"] == i);
        CHECK(m[i]["kind"] == "case");
        CHECK(m[i]["out"] == out.string());
        CHECK(fs::path(m[i]["cache"].get<std::string>()).is_absolute());
    }
    CHECK(m[1]["id"] == "n");
    const std::string mf = (out / "manifest.jsonl").string();
    // Merge before any task: no markers, exit 2.
    CHECK(run("suite merge --out " + out.string(), d).status == 2);
    REQUIRE(run("suite task --manifest " + mf + " --index 1", d).status == 0);
    const Json marker = readJson(out / "tasks/1.json");
    for (const char* k : {"index", "id", "kind", "status", "hashes", "timings", "host", "cpu",
                          "simd", "pid", "sandref"}) {
        CHECK(marker.contains(k));
    }
    CHECK(marker["status"] == "PASS");
    for (const char* k : {"render_s", "test_s", "diff_s", "total_s"}) {
        CHECK(marker["timings"][k].get<double>() >= 0.0);
    }
    const auto stamp = fs::last_write_time(out / "tasks/1.json");
    CHECK(run("suite task --manifest " + mf + " --index 1", d).status == 0);
    CHECK(fs::last_write_time(out / "tasks/1.json") == stamp);
    CHECK(run("suite task --manifest " + mf + " --index 1 --force", d).status == 0);
    CHECK(fs::last_write_time(out / "tasks/1.json") != stamp);
    const Run range = run("suite task --manifest " + mf + " --index 2", d);
    CHECK(range.status == 2);
    CHECK(range.err ==
          "sandref: error: --index 2: out of range (" + mf + " has 2 tasks, 0 to 1)\n");
    REQUIRE(run("suite task --manifest " + mf + " --index 0", d).status == 0);
    CHECK(run("suite merge --out " + out.string(), d).status == 0);
    CHECK(run("suite report --out " + out.string(), d).status == 0);
    CHECK_THAT(slurp(out / "report.html"), Contains("<a href=\"cases/n.html\">n</a>"));
    // Malformed manifests: the line and the JSON path.
    std::string text = slurp(mf);
    const std::string second = text.substr(text.find('\n') + 1);
    writeText(d / "m1.jsonl", text.substr(0, text.find('\n') + 1) +
                                  replaceAll(second, "\"kind\":\"case\"", "\"kind\":\"cases\""));
    const Run m1 = run("suite task --manifest " + (d / "m1.jsonl").string() + " --index 0", d);
    CHECK(m1.status == 2);
    CHECK(m1.err == "sandref: error: " + (d / "m1.jsonl").string() +
                        ":2: kind: unknown value 'cases' (did you mean 'case'?)\n");
    writeText(d / "m2.jsonl", text + "{\"index\": 2,\n");
    const Run m2 = run("suite task --manifest " + (d / "m2.jsonl").string() + " --index 0", d);
    CHECK(m2.status == 2);
    CHECK_THAT(m2.err, Contains((d / "m2.jsonl").string() + ":3:13: syntax error"));
    writeText(d / "m3.jsonl", second);
    const Run m3 = run("suite task --manifest " + (d / "m3.jsonl").string() + " --index 0", d);
    CHECK(m3.status == 2);
    CHECK(m3.err == "sandref: error: " + (d / "m3.jsonl").string() +
                        ":1: index: expected 0 (line 1 is task 0)\n");
    fs::remove_all(d);
}

TEST_CASE("suite plan --slurm: the array, finish and submit scripts", "[cli][suite]") {
    const fs::path d = tempDir("suite-slurm");
    const fs::path s = suiteFile(d, "\"cases\": [" + passCase("a") + ", " + passCase("b") + ", " +
                                        passCase("n", "night") + "]");
    REQUIRE(run(planCmd(s, d, "--slurm --sbatch-arg --partition=debug --sbatch-arg --time=10"), d)
                .status == 0);
    const fs::path out = fs::canonical(d / "out");
    const std::string exe = fs::canonical(kCli).string();
    CHECK(slurp(out / "slurm/array.sbatch") ==
          "#!/bin/bash\n# One array task per line of the manifest (sandref suite plan --slurm).\n"
          "#SBATCH --job-name=sandref-suite\n#SBATCH --array=0-2\n#SBATCH --output=" +
              out.string() +
              "/slurm/task-%a.log\n#SBATCH --partition=debug\n#SBATCH --time=10\n"
              "exec '" +
              exe + "' suite task --manifest '" + out.string() +
              "/manifest.jsonl' --index \"$SLURM_ARRAY_TASK_ID\"\n");
    CHECK(slurp(out / "slurm/finish.sbatch") ==
          "#!/bin/bash\n# After every array task: merge the results, then write the report.\n"
          "#SBATCH --job-name=sandref-suite-finish\n#SBATCH --output=" +
              out.string() + "/slurm/finish.log\n#SBATCH --partition=debug\n#SBATCH --time=10\n'" +
              exe + "' suite merge --out '" + out.string() + "'\nstatus=$?\n'" + exe +
              "' suite report --out '" + out.string() + "' || exit 2\nexit $status\n");
    const std::string submit = slurp(out / "slurm/submit.sh");
    CHECK_THAT(submit, Contains("jid=$(sbatch --parsable array.sbatch)\n"));
    CHECK_THAT(submit,
               Contains("fid=$(sbatch --parsable --dependency=afterok:$jid finish.sbatch)\n"));
    CHECK_THAT(submit, Contains("echo \"$jid $fid\"\n"));
    CHECK((fs::status(out / "slurm/submit.sh").permissions() & fs::perms::owner_exec) !=
          fs::perms::none);
    fs::remove_all(d);
}

TEST_CASE("suite hash: the pixels, not the file: equal for any thread count, different for a "
          "changed value",
          "[cli][suite]") {
    const fs::path d = tempDir("suite-hash");
    const std::string base = "render " + kScenes + "/dunes.json --width 64 --height 36 -q -o ";
    REQUIRE(run(base + (d / "t1.exr").string() + " --threads 1", d).status == 0);
    REQUIRE(run(base + (d / "t2.exr").string() + " --threads 2 --tile 16", d).status == 0);
    REQUIRE(run(base + (d / "r.exr").string() + " --set materials.sand.rim.power=5.5", d).status ==
            0);
    const Run h = run("suite hash " + (d / "t1.exr").string() + " " + (d / "t2.exr").string() +
                          " " + (d / "r.exr").string(),
                      d);
    REQUIRE(h.status == 0);
    REQUIRE(lines(h.out) == 3);
    const std::string h1 = h.out.substr(0, 32), h2 = h.out.substr(h.out.find('\n') + 1, 32);
    const std::string h3 = h.out.substr(h.out.rfind('\n', h.out.size() - 2) + 1, 32);
    CHECK(h1 == h2);
    CHECK(h1 != h3);
    CHECK(slurp(d / "t1.exr") != slurp(d / "t2.exr")); // the headers carry render times
    fs::remove_all(d);
}

TEST_CASE("suite hash: XXH3-128 of the documented byte string, channels in name order, rows "
          "from the top",
          "[cli][suite]") {
    const fs::path d = tempDir("suite-hash-def");
    // A 2x2 image whose channels are stored Z, A (not name order) with distinct values.
    const int w = 2, h = 2;
    std::vector<float> v; // interleaved Z, A
    for (int i = 0; i < w * h; ++i) {
        v.push_back(10.0f + static_cast<float>(i)); // Z
        v.push_back(0.25f * static_cast<float>(i)); // A
    }
    const fs::path exr = d / "za.exr";
    OIIO::ImageSpec spec(w, h, 2, OIIO::TypeDesc::FLOAT);
    spec.channelnames = {"Z", "A"};
    spec.alpha_channel = -1;
    auto out = OIIO::ImageOutput::create(exr.string());
    REQUIRE(out);
    REQUIRE(out->open(exr.string(), spec));
    REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, v.data()));
    REQUIRE(out->close());
    // docs/suites.md, "Hashes": header, names in order, then each pixel's values in name order.
    std::string bytes = "sandref-pixels 2\n2x2 2\nA\nZ\n";
    for (int i = 0; i < w * h; ++i) {
        for (const float f : {v[2 * i + 1], v[2 * i]}) {
            char b[4];
            std::memcpy(b, &f, 4); // the test machine is little-endian, as the format is
            bytes.append(b, 4);
        }
    }
    XXH128_canonical_t c;
    XXH128_canonicalFromHash(&c, XXH3_128bits(bytes.data(), bytes.size()));
    std::string expected;
    for (const unsigned char b : c.digest) {
        expected += "0123456789abcdef"[b >> 4];
        expected += "0123456789abcdef"[b & 15];
    }
    const Run r = run("suite hash " + exr.string(), d);
    REQUIRE(r.status == 0);
    CHECK(r.out == expected + "\n");
    fs::remove_all(d);
}

TEST_CASE("suite report: per renderKey, whether every machine and SIMD target made the same "
          "reference",
          "[cli][suite]") {
    const fs::path d = tempDir("suite-machines");
    const fs::path s =
        suiteFile(d, "\"cases\": [" + passCase("a") + ", " + passCase("n", "night") + "]");
    REQUIRE(run(runCmd(s, d / "x", "--simd SCALAR"), d).status == 0);
    REQUIRE(run(runCmd(s, d / "y"), d).status == 0);
    const Json rx = readJson(d / "x/out/results.json"), ry = readJson(d / "y/out/results.json");
    CHECK(caseOf(rx, "a")["reference_machine"]["simd"] == "SCALAR");
    CHECK(caseOf(ry, "a")["reference_machine"]["simd"] != "SCALAR");
    CHECK(caseOf(rx, "a")["hashes"]["reference"] == caseOf(ry, "a")["hashes"]["reference"]);
    REQUIRE(
        run("suite report --out " + (d / "x/out").string() + " --with " + (d / "y/out").string(), d)
            .status == 0);
    const std::string html = slurp(d / "x/out/report.html");
    std::size_t same = 0;
    for (std::size_t p = html.find("same\">yes (2)"); p != std::string::npos;
         p = html.find("same\">yes (2)", p + 1)) {
        ++same;
    }
    CHECK(same == 2);
    CHECK(html.find("differ\">no") == std::string::npos);
    fs::remove_all(d);
}

TEST_CASE("suite regions: plan splits a truth or high-spp reference into bands of rows; merge "
          "assembles them into the frame a whole render makes",
          "[cli][suite][region]") {
    const fs::path d = tempDir("suite-regions");
    const fs::path s = suiteFile(
        d, "\"cases\": [{\"id\": \"a\", \"scene\": \"dunes\", \"size\": \"64x36\", \"regions\": 3, "
           "\"test\": " +
               sandrefTest() +
               "},\n{\"id\": \"t\", \"scene\": \"night\", \"size\": \"64x36\", \"truth\": true, "
               "\"test\": {\"path\": \"t.exr\"}},\n"
               "{\"id\": \"q\", \"scene\": \"snow\", \"size\": \"64x36\", \"spp\": 64, \"test\": "
               "{\"path\": \"q.exr\"}},\n"
               "{\"id\": \"one\", \"scene\": \"snow\", \"size\": \"64x36\", \"spp\": 16, \"test\": "
               "{\"path\": \"q.exr\"}}]");
    REQUIRE(run(planCmd(s, d, "--split 2"), d).status == 0);
    const std::vector<Json> m = manifest(d / "out");
    std::vector<std::string> ids, kinds;
    for (const Json& l : m) {
        ids.push_back(l["id"]);
        kinds.push_back(l["kind"]);
    }
    CHECK(ids == std::vector<std::string>{"a#r0", "a#r1", "a#r2", "a", "t#r0", "t#r1", "t", "q#r0",
                                          "q#r1", "q", "one"});
    CHECK(m[0]["region"] == Json::array({0, 0, 64, 12}));
    CHECK(m[1]["region"] == Json::array({0, 12, 64, 24}));
    CHECK(m[2]["region"] == Json::array({0, 24, 64, 36}));
    CHECK(m[5]["region"] == Json::array({0, 18, 64, 36}));
    CHECK(m[3]["parts"] == 3);
    CHECK(m[3]["key"] == m[0]["key"]);
    CHECK(!m[10].contains("parts"));
    // Only case a runs from here on.
    const fs::path sa = suiteFile(
        d,
        "\"cases\": [{\"id\": \"a\", \"scene\": \"dunes\", \"size\": \"64x36\", \"regions\": 3, "
        "\"test\": " +
            sandrefTest() + "}]",
        "a.json");
    const std::string whole = (d / "whole.exr").string();
    REQUIRE(
        run("render " + kScenes + "/dunes.json --width 64 --height 36 -q -o " + whole, d).status ==
        0);
    const std::string wholeHash = run("suite hash " + whole, d).out.substr(0, 32);
    // The split reference is assembled from its bands by `sandref merge`'s library entry and is
    // the whole frame's reference, bit for bit (docs/regions.md).
    const Run r = run(runCmd(sa, d / "r"), d);
    const Json res = readJson(d / "r/out/results.json");
    CHECK(r.status == 0);
    CHECK(caseOf(res, "a")["status"] == "PASS");
    CHECK(caseOf(res, "a")["hashes"]["reference"] == wholeHash);
    CHECK(res["missing_markers"].empty());
    CHECK(temporaries(d) == 0);
    fs::remove_all(d);
}

TEST_CASE("suite task killed mid-render: no marker, its temporary swept by the next plan, and the "
          "rerun finishes",
          "[cli][suite]") {
    const fs::path d = tempDir("suite-kill");
    const fs::path s = suiteFile(d, "\"cases\": [{\"id\": \"big\", \"scene\": \"dunes\", \"size\": "
                                    "\"640x360\", \"spp\": 16, \"test\": {\"path\": \"t.exr\"}}]");
    REQUIRE(run(planCmd(s, d), d).status == 0);
    const fs::path out = fs::canonical(d / "out");
    const std::string mf = (out / "manifest.jsonl").string();
    const pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
        ::execl(kCli.c_str(), kCli.c_str(), "suite", "task", "--manifest", mf.c_str(), "--index",
                "0", static_cast<char*>(nullptr));
        ::_exit(127);
    }
    // The render's temporaries exist from before it starts until its files are complete.
    bool seen = false;
    for (int i = 0; i < 600 && !seen; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        seen = fs::exists(d / "cache/refs") && temporaries(d / "cache") > 0;
    }
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    REQUIRE(seen);
    CHECK(WIFSIGNALED(status));
    CHECK(!fs::exists(out / "tasks/0.json"));
    std::size_t refs = 0;
    for (const auto& e : fs::directory_iterator(d / "cache/refs")) {
        refs += e.path().filename().string()[0] != '.' ? 1u : 0u;
    }
    CHECK(refs == 0); // nothing but the temporaries of the killed render
    REQUIRE(run(planCmd(s, d), d).status == 0);
    CHECK(temporaries(d) == 0);
    CHECK(run("suite task --manifest " + mf + " --index 0", d).status == 0);
    CHECK(readJson(out / "tasks/0.json")["status"] == "ERROR"); // t.exr does not exist
    CHECK(temporaries(d) == 0);
    fs::remove_all(d);
}

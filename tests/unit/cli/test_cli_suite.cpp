// `sandref suite` (docs/suites.md): the suite file's errors, matrix expansion, the reference
// cache, verdicts (PASS, FAIL, XFAIL, ERROR) and exit statuses and done-markers, on 64x36 frames
// whose test images sandref itself renders. The manifest, hashes, reports and regions are
// test_cli_suite_dist.cpp.
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "suite_support.h"
#include "support/cli.h"

namespace fs = std::filesystem;
using namespace sandref::test;
using namespace sandref::test::suitefiles;
using Catch::Matchers::Contains;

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

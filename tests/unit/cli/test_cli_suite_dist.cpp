// `sandref suite` on many machines (docs/suites.md): the manifest's line format and tasks, the
// Slurm scripts, the pixel hash, the per-renderKey report, regions of a reference, and a task
// killed mid-render.
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include <unistd.h>
#include <xxhash.h>

#include "suite_support.h"
#include "support/cli.h"

namespace fs = std::filesystem;
using namespace sandref::test;
using namespace sandref::test::suitefiles;
using Catch::Matchers::Contains;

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

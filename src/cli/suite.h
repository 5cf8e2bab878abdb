// `sandref suite` (docs/suites.md): a suite file of cases (scene, options, test image, judging),
// planned into a manifest of tasks (manifest.jsonl), each task run alone (`suite task`, in this
// process with --jobs, or by Dask, Slurm or GNU parallel), then merged into results.json and
// junit.xml and shown in report.html. The pieces are split by step: suite_file.cpp reads the
// suite file, suite_plan.cpp writes the manifest and the Slurm scripts, suite_task.cpp runs a
// task, suite_merge.cpp and suite_report.cpp finish a run, suite_util.cpp holds the pixel hash,
// the machine description, the temporary sweep and the child process runner.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <functional>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "sandref/core/types.h"

namespace sandref::cli {

// Registers `sandref suite`; after parsing, `run` runs the subcommand and returns its status.
CLI::App* addSuiteCommand(CLI::App& app, std::function<int()>& run);

namespace suite {

using Json = nlohmann::ordered_json;

// Exit statuses of run, merge and task (docs/suites.md, "Exit statuses").
inline constexpr int kAllPass = 0, kCaseFailed = 1, kCouldNotRun = 2;

// The verdict of one case.
inline constexpr const char* kPass = "PASS";
inline constexpr const char* kFail = "FAIL";
inline constexpr const char* kXfail = "XFAIL";
inline constexpr const char* kError = "ERROR";
// A split case's task before `suite merge` assembled its reference (only in its marker).
inline constexpr const char* kAwaitingMerge = "AWAITING_MERGE";

struct Xfail {
    std::string reason;
    std::string hash; // the test image's pixel hash the failure is accepted for
};

// One case, every default and matrix value applied; paths absolute.
struct Case {
    std::string id;
    std::string scene;                                     // the scene file
    std::vector<std::pair<std::string, std::string>> sets; // render path -> JSON value text
    std::optional<std::string> width, height, sampling, interpolation, spp, precision;
    bool truth = false;
    // The test image: a file (`testPath`) or made by `testCommand` (placeholders expanded at
    // run time), run without a shell unless `shell`, for at most `timeout` seconds.
    std::string testPath, testCommand;
    bool shell = false;
    double timeout = 600.0;
    Json judge = Json::object(); // {"profile", "tolerances", "default", "layers", "compare"}
    std::vector<std::string> tags;
    std::optional<Xfail> xfail;
    int regions = 0; // > 1: the reference is rendered as this many bands of rows
    // The case's scene options for `sandref render` / the test command, in a fixed order.
    [[nodiscard]] std::vector<std::string> args() const;
};

struct Suite {
    std::string file;
    std::string description;
    std::vector<Case> cases;
};

// Reads and checks a suite file; throws InputError "<file>:<line>: <json path>: <what>".
[[nodiscard]] Suite readSuite(const std::string& path);
// The cases having every one of `tags` (all cases when empty), in file order.
[[nodiscard]] std::vector<const Case*> selectCases(const Suite& s,
                                                   const std::vector<std::string>& tags);

[[nodiscard]] Json caseToJson(const Case& c);
[[nodiscard]] Case caseFromJson(const Json& j);

// What `suite plan` and `suite run` take.
struct PlanOptions {
    std::string suite, out, cache; // cache empty: $XDG_CACHE_HOME/sandref/suite or ~/.cache/...
    std::vector<std::string> filter;
    bool slurm = false;
    std::vector<std::string> sbatchArgs;
    std::string simd; // --simd: every render of the run on this target
    int split = 4;    // a truth or >= 64 spp case is split into this many regions (1: never)
    int threads = 0;  // each task's render threads (0: all)
};

// One line of the manifest.
struct Task {
    int index = 0;
    std::string id, kind; // kind "case" or "region"
    std::string out, cache, manifest, suite, simd;
    Case c;
    std::string key;        // the reference's cache key when the plan split it
    int parts = 0;          // > 1: the reference is split into this many regions
    Rect region;            // kind "region": the rows of the frame it renders
    int part = 0;           // kind "region": its number among the case's regions
    int threads = 0;        // worker threads of its render (0: all)
    std::string lineDigest; // SHA-256 of its manifest line: a marker of another plan is stale
};

// Writes DIR/manifest.jsonl (and DIR/slurm/ with --slurm); returns the number of tasks.
std::size_t plan(const PlanOptions& o);
// Reads the manifest; throws InputError "<manifest>:<line>: <json path>: <what>".
[[nodiscard]] std::vector<Task> readManifest(const std::string& path);
[[nodiscard]] Task readManifestLine(const std::string& path, int index);

// Runs one task and writes its done-marker (exit 0) unless it has one and !force; returns the
// marker it wrote (nothing when it had one). Throws InputError / RenderError when it cannot
// finish (exit 2, no marker).
std::optional<Json> runTask(const Task& t, bool force);
// DIR/tasks/<index>.json, and whether a task has one.
[[nodiscard]] std::string markerPath(const std::string& out, int index);

// `suite merge`: assembles split references, diffs their cases, writes results.json and
// junit.xml; returns the exit status. `fresh` holds markers this process has just written, by
// task index (`suite run`): those are not read back from their files.
int merge(const std::string& out, const std::map<int, Json>* fresh = nullptr);
// `suite report`: DIR/report.html from results.json (and `others`' results, machines compared).
void report(const std::string& out, const std::vector<std::string>& others);

// ---- suite_util.cpp

// The pixel hash (docs/suites.md, "Hashes"): hex XXH3-128 of the image's size, its channel names
// sorted, and each channel's float values row by row, little-endian.
[[nodiscard]] std::string pixelHash(const std::string& exr);
struct Machine {
    std::string host, cpu, simd;
};
[[nodiscard]] Machine thisMachine();
// Removes OutputSet temporaries (".<name>.tmp<PID>-...") of processes that are gone, in `dir`
// and its sub-folders; returns how many.
std::size_t sweepTemporaries(const std::string& dir);
// Writes `bytes` to `path` all or nothing (an OutputSet of one file).
// `sync` false: without fsync, for files their reader validates and a rerun makes again.
void writeAtomically(const std::string& path, const std::string& bytes, const char* what,
                     bool sync = true);
[[nodiscard]] std::string readText(const std::string& path);

struct ChildResult {
    int status = -1; // exit status; -1 when killed by a signal or not started
    int signal = 0;  // the signal that ended it
    bool timedOut = false;
    std::string error;      // why it could not start
    std::string stderrTail; // the last lines of its standard error
};
// Runs `argv` (or `sh -c command` with `shell`), stdin from /dev/null, stdout discarded,
// stderr kept; killed (SIGKILL to its process group) after `timeout` seconds.
[[nodiscard]] ChildResult runChild(const std::vector<std::string>& argv, double timeout);
// Splits a command template into words (no shell): spaces separate words, '...' and "..."
// quote, placeholders expand inside words. Throws InputError on an unterminated quote.
[[nodiscard]] std::vector<std::string> splitCommand(const std::string& text);

// `s` in single quotes for /bin/sh (a quote inside as '\'').
[[nodiscard]] std::string shellQuote(const std::string& s);

// "dunes-trilinear-160x90" as a file name (anything but [A-Za-z0-9._-] becomes '_').
[[nodiscard]] std::string fileNameOf(const std::string& id);

} // namespace suite
} // namespace sandref::cli

// `sandref suite run|plan|task|merge|report|hash` (docs/suites.md): the command line of the
// suite, and `suite run`, which plans, runs every task in this process (--jobs at a time, each
// in a TBB arena of its share of the cores), merges and reports.
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include <tbb/task_arena.h>
#include <unistd.h>

#include "cli_common.h"
#include "sandref/core/error.h"
#include "sandref/core/parallel.h"
#include "sandref/core/simd.h"
#include "suite.h"
#include "suite_internal.h"

namespace sandref::cli {

namespace {

namespace fs = std::filesystem;
using namespace suite;

struct SuiteArgs {
    PlanOptions plan;
    std::string manifest, outOnly;
    int index = -1, jobs = 1;
    bool force = false, rerunFailed = false;
    std::vector<std::string> with, files;
};

void addPlanOptions(CLI::App& c, SuiteArgs& a, bool withSuite = true) {
    if (withSuite) {
        c.add_option("suite", a.plan.suite, "Suite file (docs/suites.md)")->required();
    }
    c.add_option("--out", a.plan.out, "Output folder (manifest, markers, results, report)")
        ->required();
    c.add_option("--cache", a.plan.cache,
                 "Reference cache folder (default: $XDG_CACHE_HOME/sandref/suite or "
                 "~/.cache/sandref/suite)");
    c.add_option("--filter", a.plan.filter,
                 "Only the cases with this tag (repeatable: all of them)");
    c.add_option("--split", a.plan.split,
                 "Regions a truth or >= 64 spp reference is split into (1: never)")
        ->check(CLI::Range(1, 4096))
        ->capture_default_str();
    c.add_option("--simd", a.plan.simd, "Render every reference on this SIMD target");
}

// A progress line on a terminal only.
class Progress {
public:
    explicit Progress(std::size_t total) : mTotal(total), mOn(::isatty(STDERR_FILENO) != 0) {}
    void step(const std::string& id) {
        const std::size_t done = ++mDone;
        if (!mOn) {
            return;
        }
        const std::lock_guard lock(mMutex);
        const int width = 30;
        const auto filled =
            static_cast<std::size_t>(width * static_cast<double>(done) /
                                     static_cast<double>(std::max<std::size_t>(mTotal, 1)));
        std::fprintf(stderr, "\r[%s%s] %zu/%zu %-40.40s", std::string(filled, '#').c_str(),
                     std::string(static_cast<std::size_t>(width) - filled, ' ').c_str(), done,
                     mTotal, id.c_str());
        if (done == mTotal) {
            std::fputc('\n', stderr);
        }
        std::fflush(stderr);
    }

private:
    std::size_t mTotal;
    std::atomic<std::size_t> mDone{0};
    bool mOn;
    std::mutex mMutex;
};

int runSuite(SuiteArgs& a) {
    const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    const int jobs = std::max(1, a.jobs);
    const int perJob = std::max(1, cores / jobs);
    a.plan.threads = 0; // each task's arena limits it
    if (!a.plan.simd.empty()) {
        forceSimdTarget(a.plan.simd);
    }
    plan(a.plan);
    const std::string out = fs::canonical(a.plan.out).string();
    std::vector<Task> tasks = readManifest(out + "/manifest.jsonl");
    if (a.rerunFailed) {
        for (const Task& t : tasks) {
            if (t.kind == "case" && taskDone(t)) {
                const Json m = Json::parse(readText(markerPath(out, t.index)));
                const std::string st = m.value("status", "");
                if (st == kFail || st == kError) {
                    fs::remove(markerPath(out, t.index));
                }
            }
        }
    }
    // Regions first: a split case's reference needs all of them (merge assembles it).
    std::stable_partition(tasks.begin(), tasks.end(),
                          [](const Task& t) { return t.kind == "region"; });
    Progress bar(tasks.size());
    std::atomic<std::size_t> next{0};
    std::mutex errMutex;
    // The markers written here, handed to merge instead of being read back.
    std::map<int, Json> fresh;
    std::mutex freshMutex;
    const auto worker = [&] {
        tbb::task_arena arena(perJob);
        for (std::size_t i = next++; i < tasks.size(); i = next++) {
            const Task& t = tasks[i];
            try {
                std::optional<Json> m;
                arena.execute([&] { m = runTask(t, a.force); });
                if (m) {
                    const std::lock_guard lock(freshMutex);
                    fresh.emplace(t.index, std::move(*m));
                }
            } catch (const std::exception& e) {
                const std::lock_guard lock(errMutex);
                std::cerr << "sandref: suite task " << t.index << " (" << t.id
                          << "): error: " << e.what() << '\n';
            }
            bar.step(t.id);
        }
    };
    std::vector<std::thread> pool;
    for (int j = 1; j < jobs; ++j) {
        pool.emplace_back(worker);
    }
    worker();
    for (std::thread& th : pool) {
        th.join();
    }
    const int status = merge(out, &fresh);
    report(out, {});
    const Json r = Json::parse(readText(out + "/results.json"));
    const Json& n = r["counts"];
    std::cout << "suite: " << n["total"].get<int>() << " cases: " << n[kPass].get<int>() << " "
              << kPass << ", " << n[kFail].get<int>() << " " << kFail << ", "
              << n[kXfail].get<int>() << " " << kXfail << ", " << n[kError].get<int>() << " "
              << kError << "; " << out << "/report.html\n";
    return status;
}

void printErrors(const std::string& out) {
    const Json r = Json::parse(readText(out + "/results.json"));
    for (const Json& c : r["cases"]) {
        const std::string st = c.value("status", "");
        if (st == kFail || st == kError) {
            std::string why;
            for (const Json& x : c.value("reasons", Json::array())) {
                why += (why.empty() ? "" : "; ") + x.get<std::string>();
            }
            std::cerr << "sandref: suite: " << c["id"].get<std::string>() << ": " << st << ": "
                      << why.substr(0, why.find('\n')) << '\n';
        }
    }
}

int runSuiteCommand(SuiteArgs& a, const CLI::App* runCmd, const CLI::App* planCmd,
                    const CLI::App* taskCmd, const CLI::App* mergeCmd, const CLI::App* reportCmd) {
    if (runCmd->parsed()) {
        const int st = runSuite(a);
        printErrors(fs::canonical(a.plan.out).string());
        return st;
    }
    if (planCmd->parsed()) {
        const std::size_t n = plan(a.plan);
        std::cout << "planned " << n << " tasks in " << fs::canonical(a.plan.out).string()
                  << "/manifest.jsonl\n";
        return kExitOk;
    }
    if (taskCmd->parsed()) {
        const Task t = readManifestLine(a.manifest, a.index);
        if (!t.simd.empty()) {
            forceSimdTarget(t.simd);
        }
        runTask(t, a.force);
        return kExitOk;
    }
    if (mergeCmd->parsed()) {
        const int st = merge(a.outOnly);
        printErrors(fs::canonical(a.outOnly).string());
        return st;
    }
    if (reportCmd->parsed()) {
        report(a.outOnly, a.with);
        return kExitOk;
    }
    for (const std::string& f : a.files) {
        std::cout << pixelHash(f) << (a.files.size() > 1 ? "  " + f : "") << '\n';
    }
    return kExitOk;
}

} // namespace

CLI::App* addSuiteCommand(CLI::App& app, std::function<int()>& run) {
    auto a = std::make_shared<SuiteArgs>();
    CLI::App* s = app.add_subcommand(
        "suite", "Run a suite of cases against cached references (docs/suites.md)");
    s->require_subcommand(1);
    CLI::App* runCmd = s->add_subcommand("run", "Plan, run every task here, merge and report");
    addPlanOptions(*runCmd, *a);
    runCmd->add_option("-j,--jobs", a->jobs, "Tasks run at once (the cores are shared out)")
        ->check(CLI::Range(1, 1024));
    runCmd->add_flag("--rerun-failed", a->rerunFailed, "Run again the cases that failed or erred");
    runCmd->add_flag("--force", a->force, "Run every task again, done-marker or not");
    CLI::App* planCmd = s->add_subcommand("plan", "Write DIR/manifest.jsonl (and --slurm scripts)");
    addPlanOptions(*planCmd, *a);
    planCmd->add_flag("--slurm", a->plan.slurm, "Also write DIR/slurm/ (array, finish, submit)");
    planCmd->add_option("--sbatch-arg", a->plan.sbatchArgs,
                        "An #SBATCH line for both jobs, e.g. --partition=gpu (repeatable)");
    planCmd->add_option("--threads", a->plan.threads, "Render threads of each task (0: all)")
        ->check(CLI::Range(0, kMaxThreads));
    CLI::App* taskCmd = s->add_subcommand("task", "Run one line of a manifest");
    taskCmd->add_option("--manifest", a->manifest, "DIR/manifest.jsonl")->required();
    taskCmd->add_option("--index", a->index, "The line (0-based)")->required();
    taskCmd->add_flag("--force", a->force, "Run it even when it has a done-marker");
    CLI::App* mergeCmd = s->add_subcommand("merge", "Assemble split references, judge, write "
                                                    "results.json and junit.xml");
    mergeCmd->add_option("--out", a->outOnly, "The plan's output folder")->required();
    CLI::App* reportCmd = s->add_subcommand("report", "Write DIR/report.html");
    reportCmd->add_option("--out", a->outOnly, "The plan's output folder")->required();
    reportCmd->add_option("--with", a->with,
                          "Another run's output folder, whose reference hashes are compared "
                          "(repeatable)");
    CLI::App* hashCmd = s->add_subcommand("hash", "Print the pixel hash of images");
    hashCmd->add_option("files", a->files, "EXR (or any image) files")->required();
    run = [a, runCmd, planCmd, taskCmd, mergeCmd, reportCmd, hashCmd]() -> int {
        // A suite step that cannot finish exits 2 whatever stopped it (docs/suites.md, "Exit
        // statuses"): a driver retries it, and 1 stays the verdict of a failing case.
        try {
            return runSuiteCommand(*a, runCmd, planCmd, taskCmd, mergeCmd, reportCmd);
        } catch (const std::exception& e) {
            std::cerr << "sandref: error: " << e.what() << '\n';
            return kExitBadInput;
        }
    };
    return s;
}

} // namespace sandref::cli

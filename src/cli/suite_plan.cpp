// `sandref suite plan` (docs/suites.md, "Plan, task, merge, report"): the manifest, one task per
// line, and with --slurm the job array that runs it. A case whose reference is a truth or
// high-spp frame not yet in the cache is split: one region task per band of rows, which any
// worker renders into the cache, and `suite merge` assembles.
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "sandref/core/error.h"
#include "sandref/scene/json_file.h"
#include "suite.h"
#include "suite_internal.h"

namespace sandref::cli::suite {

namespace fs = std::filesystem;

namespace {

std::string defaultCache() {
    const char* xdg = std::getenv("XDG_CACHE_HOME");
    if (xdg != nullptr && *xdg != '\0') {
        return std::string(xdg) + "/sandref/suite";
    }
    const char* home = std::getenv("HOME");
    return std::string(home != nullptr ? home : "/tmp") + "/.cache/sandref/suite";
}

std::string absoluteFolder(const std::string& dir, const char* what) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir, ec)) {
        throw InputError(dir + ": cannot create the " + what + " folder" +
                         (ec ? ": " + ec.message() : std::string()));
    }
    return fs::canonical(dir).string();
}

std::string selfPath() {
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    return ec ? std::string("sandref") : exe.string();
}

Json taskJson(const Task& t) {
    Json j = Json::object();
    j["index"] = t.index;
    j["id"] = t.id;
    j["kind"] = t.kind;
    j["suite"] = t.suite;
    j["out"] = t.out;
    j["cache"] = t.cache;
    j["simd"] = t.simd;
    j["threads"] = t.threads;
    if (t.parts > 1) {
        j["key"] = t.key;
        j["parts"] = t.parts;
    }
    if (t.kind == "region") {
        j["part"] = t.part;
        j["region"] = {t.region.x0, t.region.y0, t.region.x1, t.region.y1};
    }
    j["case"] = caseToJson(t.c);
    return j;
}

void writeSlurm(const PlanOptions& o, const std::string& out, std::size_t n) {
    const std::string dir = out + "/slurm";
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) {
        throw InputError(dir + ": cannot create the folder: " + ec.message());
    }
    const std::string self = shellQuote(selfPath());
    std::string extra;
    for (const std::string& a : o.sbatchArgs) {
        extra += "#SBATCH " + a + "\n";
    }
    const std::string array =
        "#!/bin/bash\n"
        "# One array task per line of the manifest (sandref suite plan --slurm).\n"
        "#SBATCH --job-name=sandref-suite\n"
        "#SBATCH --array=0-" +
        std::to_string(n - 1) + "\n#SBATCH --output=" + dir + "/task-%a.log\n" + extra + "exec " +
        self + " suite task --manifest " + shellQuote(out + "/manifest.jsonl") +
        " --index \"$SLURM_ARRAY_TASK_ID\"\n";
    const std::string finish =
        "#!/bin/bash\n"
        "# After every array task: merge the results, then write the report.\n"
        "#SBATCH --job-name=sandref-suite-finish\n"
        "#SBATCH --output=" +
        dir + "/finish.log\n" + extra + self + " suite merge --out " + shellQuote(out) +
        "\nstatus=$?\n" + self + " suite report --out " + shellQuote(out) +
        " || exit 2\nexit $status\n";
    const std::string submit = "#!/bin/sh\n"
                               "# Submits the array and, after it, the merge and report.\n"
                               "set -e\n"
                               "cd " +
                               shellQuote(dir) +
                               "\n"
                               "jid=$(sbatch --parsable array.sbatch)\n"
                               "jid=${jid%%;*}\n"
                               "fid=$(sbatch --parsable --dependency=afterok:$jid finish.sbatch)\n"
                               "fid=${fid%%;*}\n"
                               "echo \"$jid $fid\"\n";
    writeAtomically(dir + "/array.sbatch", array, "Slurm array script");
    writeAtomically(dir + "/finish.sbatch", finish, "Slurm finish script");
    writeAtomically(dir + "/submit.sh", submit, "Slurm submit script");
    fs::permissions(dir + "/submit.sh", fs::perms::owner_exec | fs::perms::group_exec,
                    fs::perm_options::add, ec);
}

Task taskFromJson(const JsonFile& jf) {
    const Json& j = jf.root();
    jf.checkKeys(j, "",
                 {"index", "id", "kind", "suite", "out", "cache", "simd", "threads", "key", "parts",
                  "part", "region", "case"});
    for (const char* k : {"index", "id", "kind", "out", "cache", "case"}) {
        if (!j.contains(k)) {
            jf.fail("", std::string("missing required key '") + k + "'");
        }
    }
    Task t;
    t.index = jf.integer(j["index"], "index", 0, 1 << 30);
    t.id = jf.string(j["id"], "id");
    t.kind = jf.oneOf(j["kind"], "kind", {"case", "region"});
    t.out = jf.string(j["out"], "out");
    t.cache = jf.string(j["cache"], "cache");
    t.suite = j.contains("suite") ? jf.string(j["suite"], "suite") : "";
    t.simd = j.contains("simd") ? jf.string(j["simd"], "simd") : "";
    t.threads = j.contains("threads") ? jf.integer(j["threads"], "threads", 0, 1024) : 0;
    for (const char* k : {"out", "cache"}) {
        if (!fs::path(j[k].get<std::string>()).is_absolute()) {
            jf.fail(k, "expected an absolute path");
        }
    }
    if (j.contains("parts")) {
        t.parts = jf.integer(j["parts"], "parts", 2, 4096);
        t.key = jf.string(j.at("key"), "key");
    }
    if (t.kind == "region") {
        if (t.parts < 2 || !j.contains("region") || !j.contains("part")) {
            jf.fail("", "a region task needs 'parts', 'part' and 'region'");
        }
        t.part = jf.integer(j["part"], "part", 0, t.parts - 1);
        const Json& r = jf.array(j["region"], "region");
        if (r.size() != 4) {
            jf.fail("region", "expected [x0, y0, x1, y1]");
        }
        int v[4];
        for (std::size_t i = 0; i < 4; ++i) {
            v[i] = jf.integer(r[i], JsonFile::index("region", i), 0, 1 << 20);
        }
        t.region = Rect{v[0], v[1], v[2], v[3]};
    }
    const Json& c = jf.object(j["case"], "case");
    for (const char* k : {"id", "scene", "test"}) {
        if (!c.contains(k)) {
            jf.fail("case", std::string("missing required key '") + k + "'");
        }
    }
    try {
        t.c = caseFromJson(c);
    } catch (const nlohmann::json::exception& e) {
        jf.fail("case", std::string("malformed case: ") + e.what());
    }
    return t;
}

} // namespace

std::size_t plan(const PlanOptions& o) {
    const Suite s = readSuite(o.suite);
    const std::vector<const Case*> cases = selectCases(s, o.filter);
    const std::string out = absoluteFolder(o.out, "output");
    const std::string cache = absoluteFolder(o.cache.empty() ? defaultCache() : o.cache, "cache");
    sweepTemporaries(out);
    sweepTemporaries(cache);
    std::vector<Task> tasks;
    for (const Case* c : cases) {
        Task t;
        t.kind = "case";
        t.id = c->id;
        t.c = *c;
        t.suite = s.file;
        t.out = out;
        t.cache = cache;
        t.simd = o.simd;
        t.threads = o.threads;
        // Split a truth or high-spp reference that the cache does not hold yet.
        const int wanted = c->regions > 0
                               ? c->regions
                               : (c->truth || (c->spp && std::stoi(*c->spp) >= 64) ? o.split : 1);
        if (wanted > 1) {
            try {
                const Scene scene = sceneOptions(t).load(false);
                t.key = cacheKey(scene);
                std::error_code ec;
                if (!fs::is_regular_file(referencePath(cache, t.key), ec)) {
                    const int h = scene.render.height, w = scene.render.width;
                    const int n = std::min(wanted, h);
                    t.parts = n > 1 ? n : 0;
                    for (int i = 0; i < n && n > 1; ++i) {
                        Task r = t;
                        r.kind = "region";
                        r.part = i;
                        r.id = c->id + "#r" + std::to_string(i);
                        r.region = Rect{0, i * h / n, w, (i + 1) * h / n};
                        r.index = static_cast<int>(tasks.size());
                        tasks.push_back(r);
                    }
                }
            } catch (const InputError&) {
                // A scene that does not load is the case's ERROR, reported by its task.
            }
        }
        t.index = static_cast<int>(tasks.size());
        tasks.push_back(t);
    }
    std::string text;
    for (const Task& t : tasks) {
        text += taskJson(t).dump() + "\n";
    }
    writeAtomically(out + "/manifest.jsonl", text, "manifest");
    if (o.slurm) {
        if (tasks.empty()) {
            throw InputError(o.suite + ": no case has the tags given (--filter): no job to submit");
        }
        writeSlurm(o, out, tasks.size());
    }
    return tasks.size();
}

std::vector<Task> readManifest(const std::string& path) {
    const std::string text = readText(path);
    std::vector<Task> tasks;
    std::size_t pos = 0;
    int line = 1;
    while (pos < text.size()) {
        const std::size_t nl = text.find('\n', pos);
        const std::string l = text.substr(pos, nl == std::string::npos ? nl : nl - pos);
        if (l.find_first_not_of(" \t\r") != std::string::npos) {
            const JsonFile jf = JsonFile::parse(l, path, line);
            Task t = taskFromJson(jf);
            if (t.index != static_cast<int>(tasks.size())) {
                jf.fail("index", "expected " + std::to_string(tasks.size()) + " (line " +
                                     std::to_string(line) + " is task " +
                                     std::to_string(tasks.size()) + ")");
            }
            t.manifest = path;
            t.lineDigest = sha256Of(l);
            tasks.push_back(std::move(t));
        }
        if (nl == std::string::npos) {
            break;
        }
        pos = nl + 1;
        ++line;
    }
    return tasks;
}

Task readManifestLine(const std::string& path, int index) {
    std::vector<Task> tasks = readManifest(path);
    if (index < 0 || static_cast<std::size_t>(index) >= tasks.size()) {
        throw InputError("--index " + std::to_string(index) + ": out of range (" + path + " has " +
                         std::to_string(tasks.size()) + " tasks, 0 to " +
                         std::to_string(static_cast<long>(tasks.size()) - 1) + ")");
    }
    return tasks[static_cast<std::size_t>(index)];
}

} // namespace sandref::cli::suite

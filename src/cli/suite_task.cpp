// `sandref suite task` (docs/suites.md, "Tasks"): one line of the manifest. A case task gets the
// reference (from the content-addressed cache, or rendered into it), gets the test image (a file
// or a command), judges the pair as `sandref diff --profile` does and writes its done-marker; a
// region task renders one region of a split reference into the cache.
#include <chrono>
#include <exception>
#include <filesystem>
#include <optional>

#include <tbb/task_group.h>
#include <unistd.h>

#include "cli_common.h"
#include "diff_judge.h"
#include "sandref/compare/report_html.h"
#include "sandref/core/error.h"
#include "sandref/core/files.h"
#include "sandref/core/output_files.h"
#include "suite.h"
#include "suite_internal.h"

namespace sandref::cli::suite {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

// `{name}` placeholders of `text` replaced from `values`; an unknown one stays as written.
std::string expand(const std::string& text,
                   const std::vector<std::pair<std::string, std::string>>& values) {
    std::string out;
    for (std::size_t i = 0; i < text.size(); ++i) {
        bool done = false;
        if (text[i] == '{') {
            for (const auto& [k, v] : values) {
                if (text.compare(i + 1, k.size() + 1, k + "}") == 0) {
                    out += v;
                    i += k.size() + 1;
                    done = true;
                    break;
                }
            }
        }
        if (!done) {
            out += text[i];
        }
    }
    return out;
}

std::string stem(const std::string& path) {
    return fs::path(path).stem().string();
}

void ensureFolder(const std::string& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir, ec)) {
        throw InputError(dir + ": cannot create the folder: " + ec.message());
    }
}

// The test image of a case: the file its pattern names, or what its command wrote. Fills
// `result` with the reason of an ERROR and returns "" then.
std::string testImage(const Task& t, Json& result, double& seconds) {
    const Case& c = t.c;
    const auto t0 = Clock::now();
    if (!c.testPath.empty()) {
        const std::string p = expand(c.testPath, {{"case", c.id}, {"scene", stem(c.scene)}});
        result["test_image"] = p;
        std::error_code ec;
        if (!fs::is_regular_file(p, ec)) {
            result["reasons"].push_back(
                "test image '" + p + "': " + (fs::exists(p, ec) ? "not a file" : "no such file"));
            return "";
        }
        seconds = since(t0);
        return p;
    }
    ensureFolder(t.out + "/test");
    const std::string out = t.out + "/test/" + fileNameOf(c.id) + ".exr";
    const std::string png = fs::path(out).replace_extension(".png").string();
    // Never judge an earlier run's image: the command must make it now.
    std::error_code ec;
    fs::remove(out, ec);
    fs::remove(png, ec);
    const std::vector<std::string> args = c.args();
    std::string joined, quoted;
    for (const std::string& a : args) {
        joined += (joined.empty() ? "" : " ") + a;
        quoted += (quoted.empty() ? "" : " ") + shellQuote(a);
    }
    std::vector<std::string> argv;
    std::string shown;
    if (c.shell) {
        const std::string cmd = expand(c.testCommand, {{"scene", shellQuote(c.scene)},
                                                       {"args", quoted},
                                                       {"out", shellQuote(out)},
                                                       {"png", shellQuote(png)},
                                                       {"case", shellQuote(c.id)}});
        argv = {"/bin/sh", "-c", cmd};
        shown = cmd;
    } else {
        for (const std::string& w : splitCommand(c.testCommand)) {
            if (w == "{args}") {
                argv.insert(argv.end(), args.begin(), args.end());
                continue;
            }
            argv.push_back(expand(w, {{"scene", c.scene},
                                      {"args", joined},
                                      {"out", out},
                                      {"png", png},
                                      {"case", c.id}}));
        }
        for (const std::string& a : argv) {
            shown += (shown.empty() ? "" : " ") + a;
        }
    }
    result["test_command"] = shown;
    result["test_image"] = out;
    const ChildResult r = runChild(argv, c.timeout);
    seconds = since(t0);
    std::string why;
    if (!r.error.empty()) {
        why = r.error;
    } else if (r.timedOut) {
        why = "timed out after " + formatSeconds(c.timeout) + " s (killed)";
    } else if (r.signal != 0) {
        why = "killed by signal " + std::to_string(r.signal);
    } else if (r.status != 0) {
        why = "exited with status " + std::to_string(r.status);
    } else if (!fs::is_regular_file(out, ec)) {
        why = "exited 0 but wrote no " + out;
    }
    if (!r.stderrTail.empty()) {
        result["stderr_tail"] = r.stderrTail;
    }
    if (!why.empty()) {
        result["reasons"].push_back("test command: " + why +
                                    (r.stderrTail.empty() ? "" : "; stderr: " + r.stderrTail));
        return "";
    }
    return out;
}

} // namespace

std::string markerPath(const std::string& out, int index) {
    return out + "/tasks/" + std::to_string(index) + ".json";
}

std::string formatSeconds(double s) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", s);
    return buf;
}

SceneOptions sceneOptions(const Task& t) {
    const Case& c = t.c;
    SceneOptions so;
    so.scene = c.scene;
    for (const auto& [k, v] : c.sets) {
        so.sets.push_back(k + "=" + v);
    }
    if (c.interpolation) {
        so.sets.push_back("render.interpolation=" + *c.interpolation);
    }
    so.width = c.width;
    so.height = c.height;
    so.sampling = c.sampling;
    so.spp = c.spp;
    so.precision = c.precision;
    so.truth = c.truth;
    so.threads = t.threads;
    so.simd = t.simd;
    return so;
}

std::string cacheKey(const Scene& s) {
    std::vector<std::string> files;
    for (const MeshDesc& m : s.meshes) {
        for (const std::string* p : {&m.objPath, &m.gltfPath}) {
            if (!p->empty()) {
                files.push_back(*p);
            }
        }
        if (!m.gltfPath.empty() && fs::path(m.gltfPath).extension() == ".gltf") {
            // A .gltf's buffers and images beside it are read too.
            try {
                const Json g = Json::parse(readText(m.gltfPath));
                for (const char* k : {"buffers", "images"}) {
                    for (const Json& b : g.value(k, Json::array())) {
                        const std::string uri = b.value("uri", "");
                        if (!uri.empty() && uri.rfind("data:", 0) != 0) {
                            files.push_back((fs::path(m.gltfPath).parent_path() / uri).string());
                        }
                    }
                }
            } catch (const std::exception&) {
                // The loader has read it; a file it cannot parse here adds nothing.
            }
        }
    }
    for (const Material& m : s.materials) {
        for (const auto* f : {&m.albedoTexture, &m.glitter.file, &m.sparkleMap.file,
                              &m.detail.wavyFile, &m.detail.smallFile}) {
            if (*f) {
                files.push_back((*f)->path);
            }
        }
    }
    std::sort(files.begin(), files.end());
    files.erase(std::unique(files.begin(), files.end()), files.end());
    std::string text = "sandref-suite-reference 1\n" + renderKey(s) + "\n";
    for (const std::string& f : files) {
        FileBytes b = readFileBounded(f, std::size_t{1} << 31, true);
        text += "file " + (b.problem.empty() ? sha256Of(b.bytes) : "unreadable") + "\n";
    }
    return sha256Of(text);
}

std::string referencePath(const std::string& cache, const std::string& key) {
    return cache + "/refs/" + key + ".exr";
}

std::string partPath(const std::string& cache, const std::string& key, int part, int parts) {
    return cache + "/parts/" + key + "/r" + std::to_string(part) + "of" + std::to_string(parts) +
           ".exr";
}

Json markerBase(const Task& t) {
    const Machine m = thisMachine();
    Json j = Json::object();
    j["index"] = t.index;
    j["id"] = t.id;
    j["kind"] = t.kind;
    j["line"] = t.lineDigest;
    j["host"] = m.host;
    j["cpu"] = m.cpu;
    j["simd"] = m.simd;
    j["pid"] = static_cast<long>(::getpid());
    j["sandref"] = SANDREF_VERSION;
    return j;
}

LoadedReference loadReference(const std::string& cache, const std::string& key,
                              const std::string& ref) {
    LoadedReference r;
    r.image = readImage(ref, EncodingOverride::FromFile, "--ref-encoding");
    // The reference's hash was taken when it entered the cache (its record), else now.
    r.hash = referenceMachine(cache, key).value("hash", "");
    if (r.hash.empty()) {
        const auto th = Clock::now();
        r.hash = pixelHash(r.image);
        r.hashSeconds = since(th);
    }
    return r;
}

namespace {

// The case's page, relative to the output folder.
std::string casePage(const Case& c) {
    return "cases/" + fileNameOf(c.id) + ".html";
}

// Judges the pair with the case's profile and tolerances and writes the case's page.
compare::Report judgeAndWritePage(const Task& t, Image& refImg, const Image& testImg) {
    const Case& c = t.c;
    compare::CompareOptions opt;
    opt.keepMaps = true; // the case's page
    std::optional<compare::Profile> profile;
    const Json& jd = c.judge;
    if (jd.contains("profile")) {
        profile = findProfile(jd["profile"].get<std::string>());
        if (profile->flip) {
            opt.flip.mode = *profile->flip;
        }
    }
    if (jd.contains("tolerances")) {
        const compare::ToleranceFile tf =
            compare::readToleranceFile(jd["tolerances"].get<std::string>());
        opt.patches.emplace_back("", tf.defaults);
        opt.layerThresholds = tf.layers;
    }
    if (jd.contains("default")) {
        opt.patches.emplace_back(
            "", compare::readThresholdPatch(t.suite, "judge.default",
                                            nlohmann::json::parse(jd["default"].dump()), {}));
    }
    if (jd.contains("layers")) {
        for (const auto& l : jd["layers"].items()) {
            opt.layerThresholds[l.key()] = compare::readThresholdPatch(
                t.suite, "judge.layers." + l.key(), nlohmann::json::parse(l.value().dump()), {});
        }
    }
    if (jd.contains("compare")) {
        opt.layers = jd["compare"].get<std::vector<std::string>>();
    }
    compare::Report r = judgePair(refImg, testImg, opt, profile ? &*profile : nullptr, "");
    ensureFolder(t.out + "/cases");
    writeAtomically(t.out + "/" + casePage(c), compare::reportHtml(r, refImg, testImg, {}),
                    "case report", false);
    return r;
}

} // namespace

void judgeCase(const Task& t, const std::string& ref, const std::string& test, Json& m,
               double& diffSeconds, double& hashSeconds, LoadedReference* loaded) {
    const Case& c = t.c;
    const auto t0 = Clock::now();
    std::optional<LoadedReference> own;
    if (loaded == nullptr) {
        own = loadReference(t.cache, m.value("cacheKey", ""), ref);
        loaded = &*own;
    }
    Image& refImg = loaded->image; // judgePair may tag its encoding
    const Image testImg = readImage(test);
    // The test image's hash is taken on another thread of the case's arena while the pair is
    // judged and its page written, which only read the image too (with an arena of one thread
    // it runs at wait(), after them). diff_s ends when the page is written; what the hash takes
    // beyond that is the suite's own time.
    std::string testHash;
    double testHashSeconds = 0.0;
    tbb::task_group hashing;
    hashing.run([&] {
        const auto th = Clock::now();
        testHash = pixelHash(testImg);
        testHashSeconds = since(th);
    });
    compare::Report rep;
    try {
        rep = judgeAndWritePage(t, refImg, testImg);
    } catch (...) {
        hashing.wait(); // the hash's own failure, if any, is reported instead
        throw;
    }
    const double judged = since(t0);
    hashing.wait();
    m["hashes"] = {{"reference", loaded->hash}, {"test", testHash}};
    hashSeconds = testHashSeconds + loaded->hashSeconds;
    m["page"] = casePage(c);
    m["rule"] = rep.rule;
    m["profile"] = rep.profile;
    Json layers = Json::array();
    for (const compare::LayerStats& l : rep.layers) {
        Json lj = {{"name", l.name},
                   {"status", compare::statusName(l.status)},
                   {"values", l.values},
                   {"failed", l.failed},
                   {"max", l.max.error}};
        layers.push_back(lj);
        if (l.status == compare::Status::Fail) {
            for (const std::string& r : l.reasons) {
                m["reasons"].push_back(l.name + ": " + r);
            }
        }
    }
    m["layers"] = layers;
    diffSeconds = judged - (own ? loaded->hashSeconds : 0.0);
    const bool failed = rep.status == compare::Status::Fail;
    std::string status = failed ? kFail : kPass;
    if (c.xfail) {
        const std::string h = m["hashes"]["test"].get<std::string>();
        m["xfail"] = {{"reason", c.xfail->reason}, {"hash", c.xfail->hash}};
        if (h == c.xfail->hash) {
            if (failed) {
                status = kXfail;
                m["reasons"].insert(m["reasons"].begin(), "expected failure: " + c.xfail->reason);
            } else {
                m["notes"].push_back("the expected failure (" + c.xfail->reason +
                                     ") passes now: remove its xfail");
            }
        } else if (failed) {
            m["reasons"].push_back("the test image changed (hash " + h +
                                   "): its expected failure (" + c.xfail->reason +
                                   ") was accepted for hash " + c.xfail->hash);
        } else {
            m["notes"].push_back("stale xfail: the test image changed (hash " + h +
                                 ") and passes; remove the xfail");
        }
    }
    m["status"] = status;
}

void runCaseTask(const Task& t, Json& m) {
    const Case& c = t.c;
    const auto t0 = Clock::now();
    double renderS = 0.0, testS = 0.0, diffS = 0.0, hashS = 0.0;
    m["reasons"] = Json::array();
    m["notes"] = Json::array();
    m["tags"] = c.tags;
    m["scene"] = c.scene;
    m["args"] = c.args();
    std::string ref;
    bool refError = false;
    try {
        const SceneOptions so = sceneOptions(t);
        const Scene scene = so.load(true);
        const std::string key = cacheKey(scene);
        m["renderKey"] = renderKey(scene);
        m["cacheKey"] = key;
        ref = referencePath(t.cache, key);
        std::error_code ec;
        const bool cached = fs::is_regular_file(ref, ec);
        m["cached"] = cached;
        if (!cached && t.parts > 1) {
            m["split"] = t.parts; // the reference is assembled by `suite merge`
        } else if (!cached) {
            ensureFolder(t.cache + "/refs");
            const auto tr = Clock::now();
            RenderArgs ra;
            ra.exr = ref;
            ra.png = fs::path(ref).replace_extension(".png").string();
            ra.quiet = true;
            runRender(so, ra);
            renderS = since(tr);
            m["rendered"] = true;
        }
    } catch (const std::exception& e) {
        m["reasons"].push_back(std::string("reference: ") + e.what());
        refError = true;
    }
    // While the test image is made (usually another process), the reference is read and hashed
    // on another thread of this task's arena (with an arena of one thread it happens at wait(),
    // after the test image, as before): off the case's critical path, the same bits either way.
    std::optional<LoadedReference> loaded;
    std::exception_ptr loadError;
    tbb::task_group loading;
    const bool judge = !refError && !m.contains("split");
    if (judge) {
        // Nothing of `m` is touched on the other thread: testImage writes it meanwhile.
        loading.run([&, key = m["cacheKey"].get<std::string>()] {
            try {
                loaded = loadReference(t.cache, key, ref);
            } catch (...) {
                loadError = std::current_exception();
            }
        });
    }
    const std::string test = testImage(t, m, testS);
    loading.wait();
    if (refError || test.empty()) {
        m["status"] = kError;
    } else if (m.contains("split")) {
        m["status"] = kAwaitingMerge;
    } else {
        try {
            if (loadError) {
                std::rethrow_exception(loadError);
            }
            judgeCase(t, ref, test, m, diffS, hashS, &*loaded);
        } catch (const std::exception& e) {
            m["status"] = kError;
            m["reasons"].push_back(std::string("diff: ") + e.what());
        }
    }
    if (m.value("rendered", false)) {
        // The record beside the new reference; its hash, when the judging computed it.
        writeReferenceMeta(t.cache, m["cacheKey"].get<std::string>(),
                           m["renderKey"].get<std::string>(), renderS,
                           m.contains("hashes") ? m["hashes"]["reference"].get<std::string>()
                           : loaded             ? loaded->hash
                                                : pixelHash(ref));
    }
    if (!refError && fs::exists(ref)) {
        m["reference_machine"] = referenceMachine(t.cache, m["cacheKey"].get<std::string>());
    }
    const double total = since(t0);
    m["timings"] = {
        {"render_s", renderS}, {"test_s", testS},
        {"diff_s", diffS},     {"hash_s", hashS},
        {"total_s", total},    {"suite_s", std::max(0.0, total - renderS - testS - diffS)}};
}

void writeReferenceMeta(const std::string& cache, const std::string& key, const std::string& rkey,
                        double renderSeconds, const std::string& hash) {
    const Machine mc = thisMachine();
    Json meta = {{"renderKey", rkey}, {"hash", hash},    {"host", mc.host},
                 {"cpu", mc.cpu},     {"simd", mc.simd}, {"render_s", renderSeconds}};
    writeAtomically(cache + "/refs/" + key + ".json", meta.dump(2) + "\n", "reference record",
                    false);
}

Json referenceMachine(const std::string& cache, const std::string& key) {
    try {
        return Json::parse(readText(cache + "/refs/" + key + ".json"));
    } catch (const std::exception&) {
        return Json::object();
    }
}

void runRegionTask(const Task& t, Json& m) {
    const auto t0 = Clock::now();
    const SceneOptions so = sceneOptions(t);
    const Scene scene = so.load(true);
    const std::string key = cacheKey(scene);
    if (key != t.key) {
        throw InputError(t.manifest + ": task " + std::to_string(t.index) +
                         ": the scene or its files changed since `suite plan` (cache key " + key +
                         ", planned " + t.key + "); plan again");
    }
    double renderS = 0.0;
    std::error_code ec;
    const std::string part = partPath(t.cache, key, t.part, t.parts);
    if (fs::is_regular_file(referencePath(t.cache, key), ec)) {
        m["status"] = "CACHED"; // the whole frame is there already
    } else if (fs::is_regular_file(part, ec)) {
        m["status"] = "CACHED";
    } else {
        ensureFolder(fs::path(part).parent_path().string());
        RenderArgs ra;
        ra.exr = part;
        ra.png = fs::path(part).replace_extension(".png").string();
        ra.quiet = true;
        ra.region = t.region;
        const auto tr = Clock::now();
        runRender(so, ra); // throws for a region that cannot render: exit 2, no marker
        renderS = since(tr);
        m["status"] = "RENDERED";
    }
    m["part"] = part;
    m["region"] = {t.region.x0, t.region.y0, t.region.x1, t.region.y1};
    m["cacheKey"] = key;
    const double total = since(t0);
    m["timings"] = {{"render_s", renderS}, {"test_s", 0.0},    {"diff_s", 0.0},
                    {"hash_s", 0.0},       {"total_s", total}, {"suite_s", total - renderS}};
}

std::optional<Json> doneMarker(const Task& t) {
    std::error_code ec;
    const std::string path = markerPath(t.out, t.index);
    if (!fs::is_regular_file(path, ec)) {
        return std::nullopt;
    }
    try {
        Json m = Json::parse(readText(path));
        if (m.value("line", "") == t.lineDigest) { // a marker of another plan is stale
            return m;
        }
    } catch (const std::exception&) {
        // unreadable or cut short: as if absent (docs/reliability.md)
    }
    return std::nullopt;
}

std::optional<Json> runTask(const Task& t, bool force) {
    if (!force && taskDone(t)) {
        return std::nullopt;
    }
    ensureFolder(t.out + "/tasks");
    Json m = markerBase(t);
    if (t.kind == "region") {
        runRegionTask(t, m);
    } else {
        runCaseTask(t, m);
    }
    writeAtomically(markerPath(t.out, t.index), m.dump(2) + "\n", "done-marker", false);
    return m;
}

} // namespace sandref::cli::suite

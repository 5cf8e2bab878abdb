// Pieces shared by the suite's steps (suite_task.cpp, suite_merge.cpp, cmd_suite.cpp).
#pragma once

#include <string>

#include "cli_common.h"
#include "sandref/image/image.h"
#include "suite.h"

namespace sandref::cli::suite {

// "%.6g" of a number of seconds.
[[nodiscard]] std::string formatSeconds(double s);
// The case's scene options (scene, --set, size, sampling, ...) with the task's threads and SIMD.
[[nodiscard]] SceneOptions sceneOptions(const Task& t);
// The reference's cache key (docs/suites.md, "The reference cache"): SHA-256 of renderKey and
// the digests of the files the scene reads.
[[nodiscard]] std::string cacheKey(const Scene& s);
[[nodiscard]] std::string referencePath(const std::string& cache, const std::string& key);
[[nodiscard]] std::string partPath(const std::string& cache, const std::string& key, int part,
                                   int parts);
// The fields every done-marker has: index, id, kind, host, cpu, simd, pid, sandref version.
[[nodiscard]] Json markerBase(const Task& t);
// The reference read for judging, with its pixel hash (from its record, or computed).
struct LoadedReference {
    Image image;
    std::string hash;
    double hashSeconds = 0.0; // the part of the load spent hashing (0 when the record had it)
};
// Reads the cached reference `ref` and takes its hash: the record's (cacheKey `key`), else now.
[[nodiscard]] LoadedReference loadReference(const std::string& cache, const std::string& key,
                                            const std::string& ref);
// Judges reference against test into the marker `m` (hashes, layers, page, status, xfail). The
// reference is read here unless `loaded` holds it already.
void judgeCase(const Task& t, const std::string& ref, const std::string& test, Json& m,
               double& diffSeconds, double& hashSeconds, LoadedReference* loaded = nullptr);
// The record beside a cached reference: its renderKey, pixel hash and the machine that made it.
void writeReferenceMeta(const std::string& cache, const std::string& key, const std::string& rkey,
                        double renderSeconds, const std::string& hash);
[[nodiscard]] Json referenceMachine(const std::string& cache, const std::string& key);
// The task's done-marker, when it has one written for this very manifest line.
[[nodiscard]] std::optional<Json> doneMarker(const Task& t);
[[nodiscard]] inline bool taskDone(const Task& t) {
    return doneMarker(t).has_value();
}
[[nodiscard]] std::string pixelHash(const Image& img);

} // namespace sandref::cli::suite

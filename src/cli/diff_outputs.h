// The picture and report outputs of `sandref diff` (docs/compare.md, "Reports and heat maps"):
// --heatmap, --flip-map, --heatmap-max, --heatmap-dir, --html and --junit. They follow the
// command's output rule: checked before any work, written on a pass and on a failure, all or
// nothing through the command's OutputSet, never over an input.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "sandref/compare/compare.h"
#include "sandref/core/output_files.h"

namespace sandref::cli {

struct DiffOutputArgs {
    std::string heatmap, flipMap, heatmapDir, html, junit;
    double heatmapMax = 0.0; // > 0: the top of every heat map's scale
};

// Throws InputError "<path>: <what> must be a <ext> file" unless `path` ends in `ext` (any case).
void checkExtension(const std::string& path, const char* ext, const char* what);

// Registers the options on `diff`.
void addDiffOutputOptions(CLI::App& diff, DiffOutputArgs& a);

// Writes the outputs of one run. Declare it before the run's OutputSet, so that the set's
// temporaries are gone before a --heatmap-dir folder this run created is removed.
class DiffOutputs {
public:
    // Checks every path (extension, folder, not an input, FLIP not off for --flip-map) before
    // any work; throws InputError naming the path and the problem.
    DiffOutputs(const DiffOutputArgs& a, const std::string& ref, const std::string& test,
                bool flipOff);
    ~DiffOutputs(); // removes the --heatmap-dir folder it created, unless committed
    DiffOutputs(const DiffOutputs&) = delete;
    DiffOutputs& operator=(const DiffOutputs&) = delete;

    // The comparison must keep its maps (CompareOptions::keepMaps).
    [[nodiscard]] bool needsMaps() const noexcept;
    // ... and Report::diff (CompareOptions::keepDiff).
    [[nodiscard]] bool needsDiff() const noexcept;
    // Reserves the files in `set` and writes them (after the comparison, whatever its status).
    void write(OutputSet& set, const compare::Report& r, const Image& ref, const Image& test);
    // Commits `set` and keeps the folder.
    void commit(OutputSet& set);

private:
    void reserveChecked(OutputSet& set, const std::string& path, std::string& tmp);
    const DiffOutputArgs& mArgs;
    std::string mRef, mTest;
    std::string mCreatedDir; // the --heatmap-dir folder this run created
    bool mCommitted = false;
};

} // namespace sandref::cli

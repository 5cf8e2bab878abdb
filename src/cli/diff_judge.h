// The judging step of `sandref diff` (cmd_diff.cpp), shared with `sandref suite` so that a suite
// case is judged exactly as `sandref diff REF TEST --profile NAME` judges the pair.
#pragma once

#include <string>
#include <vector>

#include "sandref/compare/compare.h"
#include "sandref/compare/profile.h"

namespace sandref::cli {

// The folders a profile name is looked up in: beside the binary (the build tree's copy), the
// installed share/sandref/profiles, then the source tree the binary was built from.
[[nodiscard]] std::vector<std::string> profileDirs();
// --profile NAME|FILE: a value with a '/' or ending in .json is a file; otherwise a name.
// Throws InputError listing the valid names for an unknown one.
[[nodiscard]] compare::Profile findProfile(const std::string& v);

// Reconciles the encodings, applies the mask (a file, or "") and the profile (or nullptr), and
// compares: `ref` may be replaced by its display codes, `opt` gains the profile's settings.
[[nodiscard]] compare::Report judgePair(Image& ref, const Image& test, compare::CompareOptions& opt,
                                        const compare::Profile* profile, const std::string& mask);

} // namespace sandref::cli

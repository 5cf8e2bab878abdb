// The project's files as the docs tests read them: the source root, a file's text, and the
// text files whose comments and prose may cite a page of docs/.
#pragma once

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace sandref::test {

namespace fs = std::filesystem;

inline const fs::path kRoot = SANDREF_SOURCE_DIR;

inline std::string readText(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

// Every text file of the project: code, headers, shaders, scripts, CMake files, suppressions
// and Markdown under src, include, tests, tools, fuzz, shaders, docs, cmake and .ci, and the
// top-level README.md and CMakeLists.txt. Test data, fuzz inputs and images are left out.
inline std::vector<fs::path> projectTextFiles() {
    const std::set<std::string> exts = {"",    ".h",     ".cpp", ".inc", ".glsl", ".vert", ".frag",
                                        ".md", ".cmake", ".txt", ".py",  ".sh",   ".supp"};
    const std::set<fs::path> skipped = {kRoot / "tests/data", kRoot / "fuzz/corpus",
                                        kRoot / "fuzz/regressions", kRoot / "docs/images"};
    std::vector<fs::path> files = {kRoot / "README.md", kRoot / "CMakeLists.txt"};
    for (const char* dir :
         {"src", "include", "tests", "tools", "fuzz", "shaders", "docs", "cmake", ".ci"}) {
        if (!fs::is_directory(kRoot / dir)) {
            continue;
        }
        for (auto it = fs::recursive_directory_iterator(kRoot / dir);
             it != fs::recursive_directory_iterator(); ++it) {
            if (it->is_directory() && skipped.count(it->path()) != 0) {
                it.disable_recursion_pending();
            } else if (it->is_regular_file() && exts.count(it->path().extension().string()) != 0) {
                files.push_back(it->path());
            }
        }
    }
    return files;
}

} // namespace sandref::test

#pragma once

#include <filesystem>
#include <string>
#include <system_error>

#include <unistd.h>

#include "sandref/core/error.h"

namespace sandref {

template <typename F>
void writeAtomically(const std::string& path, F&& write) {
    namespace fs = std::filesystem;
    const fs::path target(path);
    fs::path dir = target.parent_path();
    if (dir.empty()) {
        dir = ".";
    }
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) {
        throw RenderError(path + ": output folder does not exist");
    }
    // Same folder (so rename is atomic), same extension (OpenImageIO picks the format by it).
    const fs::path tmp = dir / ("." + target.stem().string() + ".tmp" + std::to_string(::getpid()) +
                                target.extension().string());
    try {
        write(tmp.string());
    } catch (...) {
        fs::remove(tmp, ec);
        throw;
    }
    fs::rename(tmp, target, ec);
    if (ec) {
        fs::remove(tmp, ec);
        throw RenderError(path + ": cannot write output file: " + ec.message());
    }
}

} // namespace sandref

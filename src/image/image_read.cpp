// Loads the OpenImageIO reader plugin on first use (image_read.h).
#include "sandref/image/image_read.h"

#include <cstdlib>
#include <filesystem>
#include <system_error>

#include <dlfcn.h>

#include "sandref/core/error.h"

#ifndef SANDREF_PLUGIN_BUILD_DIR
#define SANDREF_PLUGIN_BUILD_DIR ""
#endif

namespace fs = std::filesystem;

namespace sandref {

namespace {

constexpr const char* kPluginName = "libsandref_image_oiio.so";

const ImageReaderApi* loadPlugin() {
    std::vector<fs::path> dirs;
    if (const char* env = std::getenv("SANDREF_PLUGIN_DIR"); env != nullptr && *env != '\0') {
        dirs.emplace_back(env);
    }
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        dirs.push_back(exe.parent_path());
    }
    if (*SANDREF_PLUGIN_BUILD_DIR != '\0') {
        dirs.emplace_back(SANDREF_PLUGIN_BUILD_DIR);
    }
    std::string tried;
    for (const fs::path& d : dirs) {
        const fs::path p = d / kPluginName;
        if (!fs::exists(p, ec)) {
            tried += (tried.empty() ? "" : ", ") + d.string();
            continue;
        }
        // Never unloaded: the library's allocations stay attributable to the leak checker.
        void* h = ::dlopen(p.c_str(), RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
        if (h == nullptr) {
            const char* why = ::dlerror();
            throw RenderError(p.string() + ": cannot load the image reader: " +
                              (why != nullptr ? why : "dlopen failed"));
        }
        using Entry = const ImageReaderApi* (*)();
        auto entry = reinterpret_cast<Entry>(::dlsym(h, "sandref_image_reader_api_v1"));
        const ImageReaderApi* api = entry != nullptr ? entry() : nullptr;
        if (api == nullptr || api->version != 1) {
            throw RenderError(p.string() + ": is not sandref's image reader (version 1)");
        }
        return api;
    }
    throw RenderError(std::string("cannot read images: ") + kPluginName +
                      " was not found (looked in: " + tried +
                      "; set SANDREF_PLUGIN_DIR to its folder)");
}

const ImageReaderApi& plugin() {
    static const ImageReaderApi* api = loadPlugin();
    return *api;
}

} // namespace

std::string readImageFileInfo(const std::string& path, bool onlyNamedReader, ImageFileInfo& info) {
    return plugin().info(path, onlyNamedReader, info);
}

std::string decodeImageFile(const std::string& path, const ImageReadOptions& options,
                            DecodedImage& out,
                            const std::function<std::string(const ImageFileInfo&)>& check) {
    return plugin().decode(path, options, out, check);
}

} // namespace sandref

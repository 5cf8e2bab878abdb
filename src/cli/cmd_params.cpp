// `sandref params`: every scene parameter (JSON path, type, default, range, description) from
// the loader's parameter table; with --markdown, the tables of docs/scene-format.md.
#include <algorithm>
#include <iostream>

#include "cli_common.h"
#include "sandref/scene/params.h"

namespace sandref::cli {

int runParams(bool markdown) {
    if (markdown) {
        // The marker comments tools/update-scene-docs replaces between.
        for (const SceneParamTable& t : sceneParamTables()) {
            std::cout << "<!-- params:begin " << t.name << " -->\n"
                      << t.markdown << "<!-- params:end -->\n";
        }
        return kExitOk;
    }
    // Columns padded to the widest entry of all groups, the description last.
    std::size_t wPath = 0, wType = 0, wDefault = 0, wRange = 0;
    const std::vector<SceneParamGroup> groups = sceneParams();
    for (const SceneParamGroup& g : groups) {
        for (const SceneParam& p : g.params) {
            wPath = std::max(wPath, p.path.size());
            wType = std::max(wType, p.type.size());
            wDefault = std::max(wDefault, p.defaultValue.size());
            wRange = std::max(wRange, p.range.size());
        }
    }
    const auto pad = [](const std::string& s, std::size_t w) {
        return s + std::string(w - s.size() + 2, ' ');
    };
    bool first = true;
    for (const SceneParamGroup& g : groups) {
        std::cout << (first ? "" : "\n") << "# " << g.title << '\n';
        first = false;
        for (const SceneParam& p : g.params) {
            std::cout << pad(p.path, wPath) << pad(p.type, wType) << pad(p.defaultValue, wDefault)
                      << pad(p.range, wRange) << p.doc << '\n';
        }
    }
    return kExitOk;
}

} // namespace sandref::cli

// loadProbeScene (probe_scene.h).
#include "probe_scene.h"

#include <filesystem>
#include <vector>

#include <nlohmann/json.hpp>

#include "sandref/core/error.h"
#include "sandref/image/exr_pixel.h"

namespace sandref::cli {

namespace {

namespace fs = std::filesystem;

// The JSON paths where a and b differ, in a's order, into `out`.
void differences(const nlohmann::json& a, const nlohmann::json& b, const std::string& at,
                 std::vector<std::string>& out) {
    const auto join = [&](const std::string& key) { return at.empty() ? key : at + "." + key; };
    if (a.type() != b.type() || (!a.is_structured() && a != b) ||
        (a.is_array() && a.size() != b.size())) {
        out.push_back(at.empty() ? "(root)" : at);
        return;
    }
    if (a.is_object()) {
        for (auto it = a.begin(); it != a.end(); ++it) {
            if (!b.contains(it.key())) {
                out.push_back(join(it.key()));
            } else {
                differences(*it, b[it.key()], join(it.key()), out);
            }
        }
        for (auto it = b.begin(); it != b.end(); ++it) {
            if (!a.contains(it.key())) {
                out.push_back(join(it.key()));
            }
        }
    } else if (a.is_array()) {
        for (std::size_t i = 0; i < a.size(); ++i) {
            differences(a[i], b[i], at + "[" + std::to_string(i) + "]", out);
        }
    }
}

} // namespace

ProbeScene loadProbeScene(const SceneOptions& so, const std::string& like) {
    ProbeScene ps;
    if (like.empty()) {
        if (so.scene.empty()) {
            throw InputError("probe: give a scene file or --like REF.exr");
        }
        ps.scene = so.load();
        return ps;
    }
    ps.like = like;
    const ExrPixel header = readExrPixel(like);
    const std::string* settings = header.attribute("sandref:settings");
    if (settings == nullptr) {
        throw InputError(like + ": --like: no sandref:settings attribute (not written by "
                                "sandref render)");
    }
    const std::string* named = header.attribute("sandref:scene");
    const std::string* mode = header.attribute("sandref:mode");
    ps.mode = mode != nullptr ? *mode : "";
    const fs::path sceneName =
        named != nullptr && !named->empty() ? fs::path(*named) : fs::path("scene.json");
    // Where the scene's relative paths may resolve, in order, without repeats.
    std::vector<fs::path> bases;
    const auto add = [&](const fs::path& p) {
        const fs::path n = p.lexically_normal();
        for (const fs::path& b : bases) {
            if (b == n) {
                return;
            }
        }
        bases.push_back(n);
    };
    const fs::path exrDir = fs::path(like).parent_path();
    if (!so.scene.empty()) {
        add(fs::path(so.scene).parent_path());
    } else {
        add(sceneName.parent_path());
        if (sceneName.is_relative()) {
            add(exrDir / sceneName.parent_path());
        }
        add(exrDir);
        add(fs::path());
    }
    std::string firstProblem, tried;
    for (const fs::path& base : bases) {
        const std::string file = (base / sceneName.filename()).string();
        try {
            ps.scene = so.loadText(*settings, file);
            ps.baseDir = base.string();
            firstProblem.clear();
            break;
        } catch (const InputError& e) {
            const std::string what = e.what();
            if (what.find("cannot read '") == std::string::npos) {
                throw; // not a missing file: an override or the settings themselves
            }
            if (firstProblem.empty()) {
                firstProblem = what;
            }
            tried += (tried.empty() ? "'" : ", '") + (base.empty() ? "." : base.string()) + "'";
        }
    }
    if (!firstProblem.empty()) {
        throw InputError(like + ": --like: the files its scene names are not found relative to " +
                         tried + " (" + firstProblem +
                         "); give the scene file too: sandref probe SCENE --like " + like + " X Y");
    }
    if (!so.scene.empty()) {
        // The header wins; a scene file that says otherwise is named, not silently ignored.
        const Scene fromFile = so.load(false);
        std::vector<std::string> d;
        differences(nlohmann::json::parse(fromFile.resolvedJson),
                    nlohmann::json::parse(ps.scene.resolvedJson), "", d);
        for (const std::string& k : d) {
            ps.mismatch += (ps.mismatch.empty() ? "" : ", ") + k;
        }
    }
    return ps;
}

} // namespace sandref::cli

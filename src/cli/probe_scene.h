// The scene `sandref probe` probes: the scene file with the options given, or with
// `--like REF.exr` the fully resolved scene that REF.exr's header holds (sandref:settings), so
// that the probe computes the pixel at the reference's size, sampling, precision and
// overrides (docs/probe.md, "Probing a render: --like").
#pragma once

#include <string>

#include "cli_common.h"

namespace sandref::cli {

struct ProbeScene {
    Scene scene;
    std::string like;     // REF.exr, or empty
    std::string mode;     // its sandref:mode (match, truth, custom), or empty
    std::string baseDir;  // where the scene's relative file paths were found ("" = not needed)
    std::string mismatch; // with both SCENE and --like: the settings that differ (", "), or ""
};

// Without `like`: so.load(). With it: REF.exr's sandref:settings with so's overrides applied
// after them. Relative mesh and texture paths resolve against SCENE's folder when SCENE is
// given, else against the folder of sandref:scene (as named, from the current directory), the
// same below REF.exr's folder, REF.exr's folder and the current directory, the first where
// every file is found. Throws InputError naming REF.exr and the folders tried when none.
[[nodiscard]] ProbeScene loadProbeScene(const SceneOptions& so, const std::string& like);

} // namespace sandref::cli

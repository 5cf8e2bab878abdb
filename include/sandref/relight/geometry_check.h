// `sandref relight`'s geometry check (docs/relight.md, "The geometry check"): the scene's own
// coverage and window depth, rasterized at the G-buffer's size (the geometry pass's raster
// alone: no textures, no resolve), against the imported G-buffer's coverage, positions and
// normals. A G-buffer read in the wrong depth, normal or row convention fails it, with a hint
// that names the convention its data fits.
#pragma once

#include <cstddef>
#include <string>

#include "sandref/relight/gbuffer_import.h"
#include "sandref/scene/scene.h"

namespace sandref::relight {

// The bounds of the check (docs/relight.md explains each).
struct GeometryTolerance {
    double relative = 1e-3;     // position: metres per metre of view depth ...
    double absolute = 5e-3;     // ... plus metres
    double normalLength = 1e-2; // | |n| - 1 | of a decoded normal
    double normalFacing = 0.25; // cos of the largest angle to the camera-facing face normal
    double fraction = 0.01;     // the share of pixels that may exceed a bound
};

struct GeometryCheck {
    GeometryTolerance tol;
    std::size_t pixels = 0;
    // Coverage: drawn in the scene's raster, in the file, in both.
    std::size_t sceneCovered = 0, fileCovered = 0, both = 0;
    std::size_t coverageAgree = 0, coverageAgreeFlipped = 0; // pixels, the file as is / flipped
    // Over the pixels both cover: the file's position against the scene's surface point.
    double positionMax = 0, positionMean = 0, positionP99 = 0; // metres
    std::size_t offSurface = 0;                                // beyond tol.relative Z + absolute
    std::size_t behindCamera = 0, beyondFar = 0; // view depth <= 0 (or not finite), > far
    double depthRelMax = 0, depthRelP99 = 0;     // |Z_file - Z_scene| / Z_scene
    double screenMax = 0, screenP99 = 0;         // pixels from the pixel centre, the file's
                                                 // point projected
    // Over the pixels the file covers.
    double normalLengthMax = 0;    // max | |n| - 1 |
    std::size_t normalNotUnit = 0; // beyond tol.normalLength
    std::size_t normalAway = 0;    // both covered: more than acos(tol.normalFacing) from the
                                   // face normal turned to the camera
    // Octahedral declared, and the file's three normal channels decode to unit vectors in a
    // three-channel encoding on this many pixels (0: they do not).
    std::size_t threeChannelUnit = 0;
    NormalEncoding threeChannelEncoding = NormalEncoding::Signed;
    double ms = 0;       // time taken
    std::string failure; // empty: passed; else what failed, with the hint
    [[nodiscard]] bool passed() const noexcept { return failure.empty(); }
    // One line of figures (stderr, --stats, the relit EXR's header).
    [[nodiscard]] std::string summary() const;
};

[[nodiscard]] GeometryCheck checkGeometry(const Scene& scene, const ImportedGBuffer& g,
                                          const GBufferImportOptions& opt);

} // namespace sandref::relight

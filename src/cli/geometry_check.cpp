// The geometry check of a stored G-buffer against the scene (geometry_check.h, docs/relight.md).
#include "geometry_check.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "sandref/core/parallel.h"
#include "sandref/mesh/geometry.h"
#include "sandref/passes/frame.h"
#include "sandref/passes/lighting.h"

namespace sandref::cli {

namespace {

using Clock = std::chrono::steady_clock;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::uint8_t kAway = 1, kBehind = 2, kBeyondFar = 4;

// Pixels sampled for the hint: enough to name a convention, cheap at any size.
constexpr std::size_t kHintSamples = 4096;
// The share of the sample a convention must fit to be named.
constexpr double kHintFit = 0.9;

// The scene's side of one pixel: its surface point, view depth and camera-facing face normal.
struct ScenePixel {
    bool covered = false;
    DVec3 P{0.0};
    double Z = 0.0;
    DVec3 faceNormal{0.0};
};

// The largest value and the q-quantile (nearest rank) of the finite values of v.
std::pair<double, double> maxAndQuantile(std::vector<double> v, double q) {
    v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }),
            v.end());
    if (v.empty()) {
        return {0.0, 0.0};
    }
    const double mx = *std::max_element(v.begin(), v.end());
    const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return {mx, v[static_cast<std::size_t>(k)]};
}

std::string num(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", v);
    return b;
}

std::string count(std::size_t k, std::size_t of) {
    return std::to_string(k) + " of " + std::to_string(of);
}

class Checker {
public:
    Checker(const Scene& scene, const ImportedGBuffer& g, const GBufferImportOptions& opt)
        : mScene(scene), mG(g), mOpt(opt), mV(g.view), mW(g.view.width), mH(g.view.height),
          mN(static_cast<std::size_t>(mW) * static_cast<std::size_t>(mH)) {}

    GeometryCheck run() {
        const auto t0 = Clock::now();
        rasterize();
        compare();
        judge();
        mR.ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
        return mR;
    }

private:
    // The scene at the G-buffer's size: coverage, surface point and face normal per pixel.
    void rasterize() {
        const Geometry geo = buildGeometry(mScene);
        raster::RasterResult rr;
        std::vector<std::uint8_t> tiles;
        RenderStats st;
        rasterizeView(mScene, geo, DVec2{0.0}, Rect{}, mCam, rr, tiles, st);
        mScenePx.assign(mN, ScenePixel{});
        const double nearZ = mScene.camera.near, farZ = mScene.camera.far;
        const DVec3 eye(mCam.eye);
        parallelFor(0, mH, [&](int y) {
            for (int x = 0; x < mW; ++x) {
                const std::size_t i = mV.index(x, y);
                const std::uint32_t t = rr.vis.triangle[i];
                if (t == raster::kNoTriangle) {
                    continue;
                }
                ScenePixel& s = mScenePx[i];
                s.covered = true;
                s.Z = viewDepth(DepthConvention::Window, static_cast<double>(rr.vis.depth[i]),
                                nearZ, farZ);
                s.P = pointAtViewDepth(mCam, x, y, s.Z);
                const std::size_t src = rr.triangles[t].sourceTriangle;
                const DVec3 a(geo.positions[geo.indices[3 * src]]);
                const DVec3 b(geo.positions[geo.indices[3 * src + 1]]);
                const DVec3 c(geo.positions[geo.indices[3 * src + 2]]);
                DVec3 fn = glm::cross(b - a, c - a);
                const double len = glm::length(fn);
                fn = len > 0.0 ? fn / len : DVec3{0.0};
                s.faceNormal = glm::dot(fn, eye - s.P) < 0.0 ? -fn : fn;
            }
        });
    }

    // The file's position of pixel (x, y) as the lighting pass will use it.
    [[nodiscard]] DVec3 filePosition(int x, int y) const {
        const std::size_t i = mV.index(x, y);
        if (mV.hasPosition()) {
            return DVec3{mV.position[0].at(i), mV.position[1].at(i), mV.position[2].at(i)};
        }
        return DVec3(reconstructPosition(mCam, x, y, mV.windowDepth.at(i)));
    }

    [[nodiscard]] double tolerance(double Z) const {
        return mR.tol.relative * Z + mR.tol.absolute;
    }

    // Pixels of the projected point p from pixel (x, y)'s centre.
    [[nodiscard]] double screenDistance(const DVec3& p, int x, int y) const {
        const DVec4 c = mCam.viewProj * DVec4(p, 1.0);
        if (!(c.w > 0.0)) {
            return std::numeric_limits<double>::infinity();
        }
        const double px = (c.x / c.w + 1.0) * 0.5 * mW - 0.5;
        const double py = (mH - 1) - ((c.y / c.w + 1.0) * 0.5 * mH - 0.5);
        return std::hypot(px - x, py - y);
    }

    void compare() {
        GeometryCheck& r = mR;
        r.pixels = mN;
        const double farZ = mScene.camera.far;
        std::vector<double> err(mN, kNaN), rel(mN, kNaN), scr(mN, kNaN), nlen(mN, kNaN);
        std::vector<std::uint8_t> flags(mN, 0); // kAway, kBehind, kBeyondFar
        parallelFor(0, mH, [&](int y) {
            for (int x = 0; x < mW; ++x) {
                const std::size_t i = mV.index(x, y);
                const ScenePixel& s = mScenePx[i];
                if (mV.material[i] == GBuffer::kNoMaterial) {
                    continue;
                }
                const DVec3 n{mV.normal[0].at(i), mV.normal[1].at(i), mV.normal[2].at(i)};
                const double len = glm::length(n);
                nlen[i] = std::abs(len - 1.0);
                if (!s.covered) {
                    continue;
                }
                const DVec3 p = filePosition(x, y);
                err[i] = glm::length(p - s.P);
                const double Z = viewDepthOf(mCam, p);
                rel[i] = std::abs(Z - s.Z) / s.Z;
                scr[i] = screenDistance(p, x, y);
                std::uint8_t f = 0;
                f |= !(glm::dot(n, s.faceNormal) >= mR.tol.normalFacing * len) ? kAway : 0;
                f |= !(Z > 0.0) ? kBehind : 0;
                f |= Z > farZ + tolerance(farZ) ? kBeyondFar : 0;
                flags[i] = f;
            }
        });
        double sum = 0.0;
        for (int y = 0; y < mH; ++y) {
            for (int x = 0; x < mW; ++x) {
                const std::size_t i = mV.index(x, y);
                const bool sc = mScenePx[i].covered;
                const bool fc = mV.material[i] != GBuffer::kNoMaterial;
                const bool fcFlipped = mV.material[mV.index(x, mH - 1 - y)] != GBuffer::kNoMaterial;
                r.sceneCovered += sc ? 1 : 0;
                r.fileCovered += fc ? 1 : 0;
                r.coverageAgree += sc == fc ? 1 : 0;
                r.coverageAgreeFlipped += sc == fcFlipped ? 1 : 0;
                if (fc) {
                    r.normalNotUnit += !(nlen[i] <= r.tol.normalLength) ? 1 : 0;
                }
                if (!(sc && fc)) {
                    continue;
                }
                ++r.both;
                r.offSurface += !(err[i] <= tolerance(mScenePx[i].Z)) ? 1 : 0;
                r.normalAway += (flags[i] & kAway) != 0 ? 1 : 0;
                r.behindCamera += (flags[i] & kBehind) != 0 ? 1 : 0;
                r.beyondFar += (flags[i] & kBeyondFar) != 0 ? 1 : 0;
                sum += std::isfinite(err[i]) ? err[i] : 0.0;
            }
        }
        r.positionMean = r.both > 0 ? sum / static_cast<double>(r.both) : 0.0;
        std::tie(r.positionMax, r.positionP99) = maxAndQuantile(err, 0.99);
        std::tie(r.depthRelMax, r.depthRelP99) = maxAndQuantile(rel, 0.99);
        std::tie(r.screenMax, r.screenP99) = maxAndQuantile(scr, 0.99);
        r.normalLengthMax = maxAndQuantile(nlen, 0.99).first;
        threeChannelNormals();
    }

    // Octahedral normals declared where the file's Nshade.X, .Y, .Z hold unit vectors in a
    // three-channel encoding: an octahedral decode of signed x and y is a unit vector close
    // to the truth near the octahedron's corners, which neither the length nor the facing
    // test sees.
    void threeChannelNormals() {
        if (!twoChannels(mG.normals) || mG.normalChannels[2] < 0) {
            return;
        }
        const std::size_t nc = mG.image.channels.size();
        for (const NormalEncoding e : {NormalEncoding::Signed, NormalEncoding::Unorm}) {
            std::size_t unit = 0;
            for (std::size_t i = 0; i < mN; ++i) {
                if (mV.material[i] == GBuffer::kNoMaterial) {
                    continue;
                }
                const float* px = mG.image.values.data() + i * nc;
                const DVec3 n(decodeNormal(e, px[mG.normalChannels[0]], px[mG.normalChannels[1]],
                                           px[mG.normalChannels[2]]));
                unit += std::abs(glm::length(n) - 1.0) <= mR.tol.normalLength ? 1 : 0;
            }
            if (!tooMany(mR.fileCovered - unit, mR.fileCovered)) {
                mR.threeChannelUnit = unit;
                mR.threeChannelEncoding = e;
                return;
            }
        }
    }

    // Whether k of `of` pixels exceed the allowed share.
    [[nodiscard]] bool tooMany(std::size_t k, std::size_t of) const {
        return static_cast<double>(k) > mR.tol.fraction * static_cast<double>(of);
    }

    void judge() {
        GeometryCheck& r = mR;
        std::vector<std::string> fails;
        const std::size_t covered = std::max(r.sceneCovered, r.fileCovered);
        const std::size_t differ = r.pixels - r.coverageAgree;
        bool depthWrong = false, normalsWrong = false;
        if (r.coverageAgreeFlipped > r.coverageAgree && tooMany(differ, covered)) {
            fails.push_back("the coverage matches the picture upside down better (" +
                            count(r.coverageAgreeFlipped, r.pixels) + " pixels agree flipped, " +
                            std::to_string(r.coverageAgree) + " as read)");
            depthWrong = true; // the hint tries the rows with every depth convention
        } else if (tooMany(differ, covered)) {
            fails.push_back("the coverage differs from the scene's on " + count(differ, r.pixels) +
                            " pixels (the scene draws " + std::to_string(r.sceneCovered) +
                            ", the file " + std::to_string(r.fileCovered) + ")");
            depthWrong = true; // coverage from the depth's cleared value, or rows
        }
        if (r.both == 0 ? r.sceneCovered > 0 : tooMany(r.offSurface, r.both)) {
            std::string f = count(r.offSurface, r.both) +
                            " pixels lie off the scene's surface (position error max " +
                            num(r.positionMax) + " m, mean " + num(r.positionMean) + " m, p99 " +
                            num(r.positionP99) + " m; view depth relative error p99 " +
                            num(r.depthRelP99) + "; tolerance " + num(r.tol.relative) + " Z + " +
                            num(r.tol.absolute) + " m";
            if (r.behindCamera > 0) {
                f += "; " + std::to_string(r.behindCamera) + " behind the camera";
            }
            if (r.beyondFar > 0) {
                f += "; " + std::to_string(r.beyondFar) + " beyond far";
            }
            fails.push_back(f + ")");
            depthWrong = true;
        }
        if (tooMany(r.normalNotUnit, r.fileCovered)) {
            fails.push_back(count(r.normalNotUnit, r.fileCovered) +
                            " decoded normals are not unit length (| |n| - 1 | max " +
                            num(r.normalLengthMax) + ", tolerance " + num(r.tol.normalLength) +
                            ")");
            normalsWrong = true;
        }
        if (tooMany(r.normalAway, r.both)) {
            fails.push_back(count(r.normalAway, r.both) +
                            " normals point more than " +
                            num(std::acos(r.tol.normalFacing) * 180.0 / 3.14159265358979323846) +
                            " degrees away from the scene's surface");
            normalsWrong = true;
        }
        std::string normalText;
        if (r.threeChannelUnit > 0) {
            fails.push_back("the file's " + std::string(name(mG.normals)) +
                            " normals hold a unit vector in Nshade.X, .Y and .Z on " +
                            count(r.threeChannelUnit, r.fileCovered) + " pixels");
            normalText = "the normals fit --normal-encoding " +
                         std::string(name(r.threeChannelEncoding)) + " (" +
                         count(r.threeChannelUnit, r.fileCovered) + " pixels unit length)";
        }
        if (fails.empty()) {
            return;
        }
        std::string msg = "the geometry check fails: ";
        for (std::size_t k = 0; k < fails.size(); ++k) {
            msg += (k == 0 ? "" : "; ") + fails[k];
        }
        std::string hint;
        if (depthWrong) {
            hint = positionHint();
        }
        if (!normalText.empty()) {
            hint += (hint.empty() ? "" : "; ") + normalText;
        } else if (normalsWrong) {
            const std::string h = normalHint();
            hint += (hint.empty() || h.empty() ? "" : "; ") + h;
        }
        msg += hint.empty() ? "; no other convention fits the data either (is it this scene's "
                              "G-buffer?)"
                            : "; hint: " + hint;
        r.failure = msg + " (--no-geometry-check skips the check)";
    }

    // The scene pixels sampled for a hint: every k-th covered one.
    [[nodiscard]] std::vector<std::pair<int, int>> hintSample() const {
        std::vector<std::pair<int, int>> out;
        const std::size_t step = std::max<std::size_t>(1, mR.sceneCovered / kHintSamples);
        std::size_t k = 0;
        for (int y = 0; y < mH; ++y) {
            for (int x = 0; x < mW; ++x) {
                if (mScenePx[mV.index(x, y)].covered && k++ % step == 0) {
                    out.emplace_back(x, y);
                }
            }
        }
        return out;
    }

    // The depth convention and row order (and the stored position's rows) that fit the scene's
    // surface on a sample, when they are not the ones declared.
    [[nodiscard]] std::string positionHint() const {
        const std::vector<std::pair<int, int>> sample = hintSample();
        if (sample.empty()) {
            return "";
        }
        const double nearZ = mScene.camera.near, farZ = mScene.camera.far;
        const std::size_t nc = mG.image.channels.size();
        const auto fits = [&](const auto& pointAt) {
            std::size_t ok = 0;
            for (const auto& [x, y] : sample) {
                const ScenePixel& s = mScenePx[mV.index(x, y)];
                DVec3 p;
                if (pointAt(x, y, p) && glm::length(p - s.P) <= tolerance(s.Z)) {
                    ++ok;
                }
            }
            return ok;
        };
        std::size_t best = 0;
        std::string bestText;
        const auto consider = [&](std::size_t ok, const std::string& text) {
            if (ok > best) {
                best = ok;
                bestText = text;
            }
        };
        const std::string flipText = mOpt.flipY ? "without --flip-y" : "--flip-y";
        for (const bool flip : {false, true}) {
            const auto row = [&](int y) { return flip ? mH - 1 - y : y; };
            if (mV.hasPosition() && mG.storedPosition) {
                consider(fits([&](int x, int y, DVec3& p) {
                             const std::size_t i = mV.index(x, row(y));
                             p = DVec3{mV.position[0].at(i), mV.position[1].at(i),
                                       mV.position[2].at(i)};
                             return true;
                         }),
                         flip ? flipText : "as declared");
            }
            if (mG.depthChannel < 0) {
                continue;
            }
            for (const DepthConvention c : kDepthConventions) {
                const std::size_t ok = fits([&](int x, int y, DVec3& p) {
                    const float d =
                        mG.image.values[mV.index(x, row(y)) * nc +
                                        static_cast<std::size_t>(mG.depthChannel)];
                    if (!depthCovered(c, d)) {
                        return false;
                    }
                    p = pointAtViewDepth(mCam, x, y,
                                         viewDepth(c, static_cast<double>(d), nearZ, farZ));
                    return true;
                });
                std::string text = "--depth " + std::string(name(c));
                if (mG.storedPosition) {
                    text += " --position reconstruct";
                }
                if (flip) {
                    text += " " + flipText;
                }
                const bool declared = !flip && !mG.storedPosition && c == mG.depth;
                consider(ok, declared ? "as declared" : text);
            }
        }
        if (bestText == "as declared" ||
            static_cast<double>(best) < kHintFit * static_cast<double>(sample.size())) {
            return "";
        }
        return "the data fits " + bestText + " (" + count(best, sample.size()) +
               " sampled pixels on the surface)";
    }

    // The normal encoding that gives unit normals facing the camera on a sample, when it is not
    // the one declared.
    [[nodiscard]] std::string normalHint() const {
        std::vector<std::pair<int, int>> sample;
        for (const auto& xy : hintSample()) {
            if (mV.material[mV.index(xy.first, xy.second)] != GBuffer::kNoMaterial) {
                sample.push_back(xy);
            }
        }
        const std::size_t nc = mG.image.channels.size();
        const auto raw = [&](std::size_t i, int c) {
            const int k = mG.normalChannels[static_cast<std::size_t>(c)];
            if (k < 0) {
                return 0.0f;
            }
            const float v = mG.image.values[i * nc + static_cast<std::size_t>(k)];
            // Unorm normals were decoded in place: encode them back.
            return mG.normals == NormalEncoding::Unorm ? 0.5f * v + 0.5f : v;
        };
        std::size_t best = 0;
        NormalEncoding bestEnc = mG.normals;
        for (const NormalEncoding e : kNormalEncodings) {
            if (!twoChannels(e) && mG.normalChannels[2] < 0) {
                continue;
            }
            std::size_t ok = 0;
            for (const auto& [x, y] : sample) {
                const std::size_t i = mV.index(x, y);
                const DVec3 n(decodeNormal(e, raw(i, 0), raw(i, 1), raw(i, 2)));
                const double len = glm::length(n);
                ok += std::abs(len - 1.0) <= mR.tol.normalLength &&
                              glm::dot(n, mScenePx[i].faceNormal) >= mR.tol.normalFacing * len
                          ? 1
                          : 0;
            }
            if (ok > best) {
                best = ok;
                bestEnc = e;
            }
        }
        if (bestEnc == mG.normals ||
            static_cast<double>(best) < kHintFit * static_cast<double>(sample.size())) {
            return "";
        }
        return "the normals fit --normal-encoding " + std::string(name(bestEnc)) + " (" +
               count(best, sample.size()) + " sampled normals unit length and facing the camera)";
    }


    const Scene& mScene;
    const ImportedGBuffer& mG;
    const GBufferImportOptions& mOpt;
    const GBufferView& mV;
    const int mW, mH;
    const std::size_t mN;
    CameraSetup mCam;
    std::vector<ScenePixel> mScenePx;
    GeometryCheck mR;
};

} // namespace

std::string GeometryCheck::summary() const {
    return "geometry check " + std::string(passed() ? "passed" : "FAILED") + ": coverage " +
           count(coverageAgree, pixels) + " pixels agree (" + std::to_string(sceneCovered) +
           " drawn in the scene, " + std::to_string(fileCovered) + " in the file); position over " +
           std::to_string(both) + " pixels: max " + num(positionMax) + " m, mean " +
           num(positionMean) + " m, p99 " + num(positionP99) + " m, " +
           std::to_string(offSurface) + " beyond " + num(tol.relative) + " Z + " +
           num(tol.absolute) + " m; view depth relative max " + num(depthRelMax) + ", p99 " +
           num(depthRelP99) + "; screen max " + num(screenMax) + " px, p99 " + num(screenP99) +
           " px; normals | |n| - 1 | max " + num(normalLengthMax) + ", " +
           std::to_string(normalNotUnit) + " not unit, " + std::to_string(normalAway) +
           " facing away; " + num(ms) + " ms";
}

GeometryCheck checkGeometry(const Scene& scene, const ImportedGBuffer& g,
                            const GBufferImportOptions& opt) {
    return Checker(scene, g, opt).run();
}

} // namespace sandref::cli

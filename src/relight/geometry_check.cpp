// The geometry check of a stored G-buffer against the scene (geometry_check.h, docs/relight.md).
#include "sandref/relight/geometry_check.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "sandref/core/buffer.h"
#include "sandref/core/parallel.h"
#include "sandref/mesh/geometry.h"
#include "sandref/passes/frame.h"
#include "sandref/passes/lighting.h"

namespace sandref::relight {

namespace {

using Clock = std::chrono::steady_clock;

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
std::pair<double, double> maxAndQuantile(Buffer<float> v, double q) {
    v.erase(std::remove_if(v.begin(), v.end(), [](float x) { return !std::isfinite(x); }), v.end());
    if (v.empty()) {
        return {0.0, 0.0};
    }
    const double mx = static_cast<double>(*std::max_element(v.begin(), v.end()));
    const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return {mx, static_cast<double>(v[static_cast<std::size_t>(k)])};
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
    // The scene at the G-buffer's size: its visibility, and the face normal of each set-up
    // triangle.
    void rasterize() {
        const Geometry geo = buildGeometry(mScene);
        std::vector<std::uint8_t> tiles;
        RenderStats st;
        rasterizeView(mScene, geo, DVec2{0.0}, Rect{}, mCam, mRaster, tiles, st);
        mInvViewProj = inverseViewProj<float>(mCam);
        mFaceNormal.resize(mRaster.triangles.size());
        for (std::size_t t = 0; t < mRaster.triangles.size(); ++t) {
            const std::size_t src = mRaster.triangles[t].sourceTriangle;
            const DVec3 a(geo.positions[geo.indices[3 * src]]);
            const DVec3 b(geo.positions[geo.indices[3 * src + 1]]);
            const DVec3 c(geo.positions[geo.indices[3 * src + 2]]);
            const DVec3 fn = glm::cross(b - a, c - a);
            const double len = glm::length(fn);
            mFaceNormal[t] = len > 0.0 ? fn / len : DVec3{0.0};
        }
    }

    // The scene's side of pixel (x, y).
    [[nodiscard]] ScenePixel scenePixel(int x, int y) const {
        ScenePixel s;
        const std::size_t i = mV.index(x, y);
        const std::uint32_t t = mRaster.vis.triangle[i];
        if (t == raster::kNoTriangle) {
            return s;
        }
        s.covered = true;
        s.Z = viewDepth(DepthConvention::Window, static_cast<double>(mRaster.vis.depth[i]),
                        mScene.camera.near, mScene.camera.far);
        s.P = pointAtViewDepth(mCam, x, y, s.Z);
        const DVec3& fn = mFaceNormal[t];
        s.faceNormal = glm::dot(fn, DVec3(mCam.eye) - s.P) < 0.0 ? -fn : fn;
        return s;
    }

    [[nodiscard]] bool sceneCovers(std::size_t i) const {
        return mRaster.vis.triangle[i] != raster::kNoTriangle;
    }

    // The file's position of pixel (x, y) as the lighting pass will use it.
    [[nodiscard]] DVec3 filePosition(int x, int y) const {
        const std::size_t i = mV.index(x, y);
        if (mV.hasPosition()) {
            return DVec3{mV.position[0].at(i), mV.position[1].at(i), mV.position[2].at(i)};
        }
        return DVec3(reconstructPosition(mCam, mInvViewProj, x, y, mV.windowDepth.at(i)));
    }

    [[nodiscard]] double tolerance(double Z) const { return mR.tol.relative * Z + mR.tol.absolute; }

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

    // Per row (rows run in parallel; the sums are added in row order afterwards, so the
    // figures do not depend on the threads).
    struct RowCounts {
        std::size_t sceneCovered = 0, fileCovered = 0, agree = 0, agreeFlipped = 0, both = 0,
                    off = 0, away = 0, behind = 0, beyondFar = 0, notUnit = 0;
        double sum = 0.0;
    };

    void compare() {
        GeometryCheck& r = mR;
        r.pixels = mN;
        const double farZ = mScene.camera.far;
        const float nan = std::numeric_limits<float>::quiet_NaN();
        // Every pixel's figures are written in the loop (NaN where there is none), so the
        // planes' pages are first touched there, in parallel.
        std::array<Buffer<float>, 4> planes;
        for (Buffer<float>& p : planes) {
            resizeForOverwrite(p, mN);
        }
        Buffer<float>&err = planes[0], &rel = planes[1], &scr = planes[2], &nlen = planes[3];
        std::vector<RowCounts> rows(static_cast<std::size_t>(mH));
        parallelFor(0, mH, [&](int y) {
            RowCounts& rc = rows[static_cast<std::size_t>(y)];
            for (int x = 0; x < mW; ++x) {
                const std::size_t i = mV.index(x, y);
                err[i] = rel[i] = scr[i] = nlen[i] = nan;
                const bool sc = sceneCovers(i);
                const bool fc = mV.material[i] != GBuffer::kNoMaterial;
                const bool fcFlipped = mV.material[mV.index(x, mH - 1 - y)] != GBuffer::kNoMaterial;
                rc.sceneCovered += sc ? 1 : 0;
                rc.fileCovered += fc ? 1 : 0;
                rc.agree += sc == fc ? 1 : 0;
                rc.agreeFlipped += sc == fcFlipped ? 1 : 0;
                if (!fc) {
                    continue;
                }
                const DVec3 n{mV.normal[0].at(i), mV.normal[1].at(i), mV.normal[2].at(i)};
                const double len = glm::length(n);
                const double dev = std::abs(len - 1.0);
                nlen[i] = static_cast<float>(dev);
                rc.notUnit += !(dev <= r.tol.normalLength) ? 1 : 0;
                if (!sc) {
                    continue;
                }
                const ScenePixel s = scenePixel(x, y);
                const DVec3 p = filePosition(x, y);
                const double e = glm::length(p - s.P);
                const double Z = viewDepthOf(mCam, p);
                err[i] = static_cast<float>(e);
                rel[i] = static_cast<float>(std::abs(Z - s.Z) / s.Z);
                scr[i] = static_cast<float>(screenDistance(p, x, y));
                ++rc.both;
                rc.off += !(e <= tolerance(s.Z)) ? 1 : 0;
                rc.away += !(glm::dot(n, s.faceNormal) >= r.tol.normalFacing * len) ? 1 : 0;
                rc.behind += !(Z > 0.0) ? 1 : 0;
                rc.beyondFar += Z > farZ + tolerance(farZ) ? 1 : 0;
                rc.sum += std::isfinite(e) ? e : 0.0;
            }
        });
        double sum = 0.0;
        for (const RowCounts& rc : rows) {
            r.sceneCovered += rc.sceneCovered;
            r.fileCovered += rc.fileCovered;
            r.coverageAgree += rc.agree;
            r.coverageAgreeFlipped += rc.agreeFlipped;
            r.both += rc.both;
            r.offSurface += rc.off;
            r.normalAway += rc.away;
            r.behindCamera += rc.behind;
            r.beyondFar += rc.beyondFar;
            r.normalNotUnit += rc.notUnit;
            sum += rc.sum;
        }
        r.positionMean = r.both > 0 ? sum / static_cast<double>(r.both) : 0.0;
        std::array<std::pair<double, double>, 4> q;
        parallelFor(std::size_t(0), planes.size(),
                    [&](std::size_t k) { q[k] = maxAndQuantile(std::move(planes[k]), 0.99); });
        std::tie(r.positionMax, r.positionP99) = q[0];
        std::tie(r.depthRelMax, r.depthRelP99) = q[1];
        std::tie(r.screenMax, r.screenP99) = q[2];
        r.normalLengthMax = q[3].first;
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
            fails.push_back(count(r.normalAway, r.both) + " normals point more than " +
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
                if (sceneCovers(mV.index(x, y)) && k++ % step == 0) {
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
                const ScenePixel s = scenePixel(x, y);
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
                consider(
                    fits([&](int x, int y, DVec3& p) {
                        const std::size_t i = mV.index(x, row(y));
                        p = DVec3{mV.position[0].at(i), mV.position[1].at(i), mV.position[2].at(i)};
                        return true;
                    }),
                    flip ? flipText : "as declared");
            }
            if (mG.depthChannel < 0) {
                continue;
            }
            for (const DepthConvention c : kDepthConventions) {
                const std::size_t ok = fits([&](int x, int y, DVec3& p) {
                    const float d = mG.image.values[mV.index(x, row(y)) * nc +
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
                              glm::dot(n, scenePixel(x, y).faceNormal) >= mR.tol.normalFacing * len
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
    Mat4 mInvViewProj{1.0f}; // inverseViewProj<float>(mCam), once for every pixel
    raster::RasterResult mRaster;
    std::vector<DVec3> mFaceNormal; // per set-up triangle, unit (zero when degenerate)
    GeometryCheck mR;
};

} // namespace

std::string GeometryCheck::summary() const {
    return "geometry check " + std::string(passed() ? "passed" : "FAILED") + ": coverage " +
           count(coverageAgree, pixels) + " pixels agree (" + std::to_string(sceneCovered) +
           " drawn in the scene, " + std::to_string(fileCovered) + " in the file); position over " +
           std::to_string(both) + " pixels: max " + num(positionMax) + " m, mean " +
           num(positionMean) + " m, p99 " + num(positionP99) + " m, " + std::to_string(offSurface) +
           " beyond " + num(tol.relative) + " Z + " + num(tol.absolute) +
           " m; view depth relative max " + num(depthRelMax) + ", p99 " + num(depthRelP99) +
           "; screen max " + num(screenMax) + " px, p99 " + num(screenP99) +
           " px; normals | |n| - 1 | max " + num(normalLengthMax) + ", " +
           std::to_string(normalNotUnit) + " not unit, " + std::to_string(normalAway) +
           " facing away; " + num(ms) + " ms";
}

GeometryCheck checkGeometry(const Scene& scene, const ImportedGBuffer& g,
                            const GBufferImportOptions& opt) {
    return Checker(scene, g, opt).run();
}

} // namespace sandref::relight

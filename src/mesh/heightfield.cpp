// Procedural dune field (docs/scene-format.md, "Height field"). Transverse dunes: crest lines
// across the wind with a long, gently convex windward slope and a short slip face at the angle
// of repose; crests meander (domain warp by value noise), vary in height, and a second crest
// train at a slight angle merges into the first (smooth maximum) where a noise mask lets it,
// which gives the bifurcating, Y-shaped crests of real dune fields. A long-wavelength swell
// rolls underneath. Everything is evaluated in double and depends only on the seed.
#include <algorithm>
#include <cmath>
#include <numbers>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "mesh_internal.h"
#include "sandref/core/hash.h"
#include "sandref/core/parallel.h"
#include "sandref/mesh/mesh.h"

namespace sandref {
namespace {

constexpr double kSlipFaceDeg = 28.0;           // slip face slope: below the ~30-34 deg angle of
                                                // repose, leaving margin for the warp's curvature
constexpr double kMaxLeeFraction = 0.3;         // slip face at most 30% of a wavelength; taller
                                                // crests are capped so the windward stays gentle
constexpr double kWarpAmplitude = 0.35;         // crest meander, in wavelengths
constexpr double kWarpScaleAlong = 6.0;         // warp noise cell along the wind, in wavelengths
constexpr double kWarpScaleAcross = 3.0;        // ... and along the crests
constexpr double kHeightScale = 3.0;            // crest height modulation cell, in wavelengths
constexpr double kMaskScale = 4.0;              // second-train mask cell, in wavelengths
constexpr double kSwellScale = 7.0;             // swell cell, in wavelengths
constexpr double kSwellAmplitude = 0.3;         // swell height, in dune heights
constexpr double kSecondTrainDeg = 14.0;        // second crest train's angle to the first
constexpr double kSecondTrainWavelength = 0.77; // ... and its relative spacing
constexpr double kSmoothMaxWidth = 0.25;        // smooth-max blend width, in dune heights
constexpr double kRippleWavelength = 1.5;       // geometric ripple spacing along the wind, metres

// A uniform value in [-1, 1] for lattice point (i, j) of one noise field (spec §9.0 hashing).
double lattice(std::uint32_t field, std::int64_t i, std::int64_t j) {
    const std::uint32_t h = pcgHash(
        field ^ pcgHash(static_cast<std::uint32_t>(i) + pcgHash(static_cast<std::uint32_t>(j))));
    return static_cast<double>(h >> 8) * (2.0 / 16777216.0) - 1.0;
}

struct NoiseSample {
    double value, du, dv; // value in [-1, 1] and its partial derivatives (per lattice unit)
};

// Value noise with quintic interpolation: C2, so the warp's gradient is smooth.
NoiseSample valueNoise(std::uint32_t field, double u, double v) {
    const double fu0 = std::floor(u), fv0 = std::floor(v);
    const auto i = static_cast<std::int64_t>(fu0);
    const auto j = static_cast<std::int64_t>(fv0);
    const double fu = u - fu0, fv = v - fv0;
    const double a = lattice(field, i, j), b = lattice(field, i + 1, j);
    const double c = lattice(field, i, j + 1), d = lattice(field, i + 1, j + 1);
    const auto fade = [](double t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); };
    const auto fadeD = [](double t) { return 30.0 * t * t * (t - 1.0) * (t - 1.0); };
    const double su = fade(fu), sv = fade(fv);
    const double k = a - b - c + d;
    return {a + (b - a) * su + (c - a) * sv + k * su * sv, fadeD(fu) * ((b - a) + k * sv),
            fadeD(fv) * ((c - a) + k * su)};
}

double smoothstep(double e0, double e1, double x) {
    const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
    return t * t * (3.0 - 2.0 * t);
}

// Polynomial smooth maximum: its gradient is a convex blend of the two gradients, so it never
// makes a slope steeper than the steeper of its inputs.
double smoothMax(double a, double b, double k) {
    if (!(k > 0.0)) {
        return std::max(a, b);
    }
    const double h = std::max(k - std::abs(a - b), 0.0) / k;
    return std::max(a, b) + h * h * k * 0.25;
}

// One crest train's profile at phase phi with phase gradient magnitude g (1/m), crest height
// hMax. Phase runs downwind: windward rise over (1 - a) of a period, slip face over a.
double duneProfile(double phi, double g, double hMax) {
    const double tanRepose = std::tan(kSlipFaceDeg * std::numbers::pi / 180.0);
    // Cap the height so that the slip face fits in kMaxLeeFraction of the local period.
    const double h = std::min(hMax, kMaxLeeFraction * tanRepose / g);
    const double a = h * g / tanRepose; // slip face length in periods: slope = h*g/a = tan
    const double f = phi - std::floor(phi);
    if (f < 1.0 - a) {
        const double u = f / (1.0 - a);
        return h * u * u * (2.0 - u); // flat trough, convex rise, slope h*g/(1-a) at the brink
    }
    return h * (1.0 - (f - (1.0 - a)) / a);
}

struct Fields {
    std::uint32_t warp, height, mask, swell;
    double offset0, offset1;
};

Fields fieldsFor(std::uint32_t seed) {
    constexpr std::uint32_t kGolden = 0x9E3779B9u; // decorrelates the per-field seeds
    Fields f{};
    f.warp = pcgHash(seed + 1u * kGolden);
    f.height = pcgHash(seed + 2u * kGolden);
    f.mask = pcgHash(seed + 3u * kGolden);
    f.swell = pcgHash(seed + 4u * kGolden);
    f.offset0 = static_cast<double>(pcgHash(seed + 5u * kGolden) >> 8) / 16777216.0;
    f.offset1 = static_cast<double>(pcgHash(seed + 6u * kGolden) >> 8) / 16777216.0;
    return f;
}

double duneHeightWith(const HeightFieldDesc& d, const Fields& fl, double x, double z) {
    const DVec2 w = glm::normalize(d.wind);
    const double s = x * w.x + z * w.y;  // along the wind
    const double t = -x * w.y + z * w.x; // along the crests
    const double lambda = d.duneWavelength;
    const double hDune = d.duneHeight;

    const double amp = kWarpAmplitude * lambda;
    const double ls = kWarpScaleAlong * lambda, lt = kWarpScaleAcross * lambda;
    const NoiseSample warp = valueNoise(fl.warp, s / ls, t / lt);
    const double warpS = amp * warp.du / ls, warpT = amp * warp.dv / lt; // d(warp)/ds, /dt
    const double shifted = amp * warp.value;

    const NoiseSample hn =
        valueNoise(fl.height, s / (kHeightScale * lambda), t / (kHeightScale * lambda));
    const double crest = hDune * (0.6 + 0.4 * hn.value); // 0.2 .. 1 times the dune height

    // Train 0: crests exactly across the wind.
    const double phi0 = (s + shifted) / lambda + fl.offset0;
    const double g0 = std::hypot(1.0 + warpS, warpT) / lambda;
    const double p0 = duneProfile(phi0, g0, crest);

    // Train 1: rotated and tighter, present where the mask allows.
    const double th = kSecondTrainDeg * std::numbers::pi / 180.0;
    const double l1 = kSecondTrainWavelength * lambda;
    const double phi1 = (s * std::cos(th) + t * std::sin(th) + shifted) / l1 + fl.offset1;
    const double g1 = std::hypot(std::cos(th) + warpS, std::sin(th) + warpT) / l1;
    const NoiseSample mn =
        valueNoise(fl.mask, s / (kMaskScale * lambda), t / (kMaskScale * lambda));
    const double mask = smoothstep(-0.2, 0.4, mn.value);
    const double p1 = mask * duneProfile(phi1, g1, crest);

    const double dunes = smoothMax(p0, p1, kSmoothMaxWidth * hDune);
    const NoiseSample sw =
        valueNoise(fl.swell, s / (kSwellScale * lambda), t / (kSwellScale * lambda));
    const double swell = kSwellAmplitude * hDune * sw.value;
    const double ripple = d.ripple * std::sin(2.0 * std::numbers::pi * s / kRippleWavelength);
    return dunes + swell + ripple;
}

} // namespace

double duneHeight(const HeightFieldDesc& desc, double x, double z) {
    return duneHeightWith(desc, fieldsFor(desc.seed), x, z);
}

Mesh buildHeightField(const HeightFieldDesc& desc, const Transform& xf, int material) {
    const Fields fl = fieldsFor(desc.seed);
    const int nx = desc.resX + 1, nz = desc.resZ + 1;
    const double dx = desc.sizeX / desc.resX, dz = desc.sizeZ / desc.resZ;
    const double x0 = -0.5 * desc.sizeX, z0 = -0.5 * desc.sizeZ;

    // Heights on the grid plus a one-cell border, so central differences need no special case.
    const int ex = nx + 2, ez = nz + 2;
    std::vector<double> h(static_cast<std::size_t>(ex) * static_cast<std::size_t>(ez));
    parallelFor(tbb::blocked_range<int>(0, ez), [&](const tbb::blocked_range<int>& rows) {
        for (int j = rows.begin(); j < rows.end(); ++j) {
            for (int i = 0; i < ex; ++i) {
                h[static_cast<std::size_t>(j) * static_cast<std::size_t>(ex) +
                  static_cast<std::size_t>(i)] =
                    duneHeightWith(desc, fl, x0 + (i - 1) * dx, z0 + (j - 1) * dz);
            }
        }
    });
    const auto at = [&](int i, int j) {
        return h[static_cast<std::size_t>(j + 1) * static_cast<std::size_t>(ex) +
                 static_cast<std::size_t>(i + 1)];
    };

    Mesh mesh;
    mesh.material = material;
    const std::size_t count = static_cast<std::size_t>(nx) * static_cast<std::size_t>(nz);
    mesh.positions.resize(count);
    mesh.normals.resize(count);
    mesh.uvs.resize(count);
    parallelFor(tbb::blocked_range<int>(0, nz), [&](const tbb::blocked_range<int>& rows) {
        for (int j = rows.begin(); j < rows.end(); ++j) {
            for (int i = 0; i < nx; ++i) {
                const std::size_t v = static_cast<std::size_t>(j) * static_cast<std::size_t>(nx) +
                                      static_cast<std::size_t>(i);
                const double x = x0 + i * dx, z = z0 + j * dz;
                // Spec §8.1: central differences with the grid spacing.
                const double hx = (at(i + 1, j) - at(i - 1, j)) / (2.0 * dx);
                const double hz = (at(i, j + 1) - at(i, j - 1)) / (2.0 * dz);
                const DVec3 n = glm::normalize(DVec3(-hx, 1.0, -hz));
                mesh.positions[v] = Vec3(DVec3(x, at(i, j), z));
                mesh.normals[v] = Vec3(n);
                mesh.uvs[v] = Vec2(DVec2(x, z));
            }
        }
    });

    // Two triangles per cell, counter-clockwise seen from +Y: (i,j) -> (i,j+1) -> (i+1,j).
    mesh.indices.reserve(static_cast<std::size_t>(desc.resX) * static_cast<std::size_t>(desc.resZ) *
                         6);
    for (int j = 0; j < desc.resZ; ++j) {
        for (int i = 0; i < desc.resX; ++i) {
            const auto idx = [nx](int a, int b) { return static_cast<std::uint32_t>(b * nx + a); };
            mesh.indices.insert(mesh.indices.end(),
                                {idx(i, j), idx(i, j + 1), idx(i + 1, j), idx(i + 1, j),
                                 idx(i, j + 1), idx(i + 1, j + 1)});
        }
    }
    detail::transformMesh(mesh, xf);
    return mesh;
}

} // namespace sandref

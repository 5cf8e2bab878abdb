// FLIP's colour constants: the RGB <-> XYZ matrices and the largest colour distance, derived
// once; and the colour pieces flip.h exposes for tests.
#include <array>
#include <cmath>

#include "flip_color.h"
#include "sandref/compare/flip.h"

namespace sandref::compare {

namespace {

using Mat3 = std::array<std::array<double, 3>, 3>;

// Linear Rec.709 RGB -> XYZ, derived from the primaries and the D65 white point at
// (0.31271, 0.32902), the white of the published constants (Xn = 0.950428545, Zn = 1.088900371).
Mat3 rgbToXyzMatrix() {
    const double xy[3][2] = {{0.64, 0.33}, {0.30, 0.60}, {0.15, 0.06}};
    const double wx = 0.31271, wy = 0.32902;
    const double W[3] = {wx / wy, 1.0, (1.0 - wx - wy) / wy};
    Mat3 P{}; // columns: the primaries' XYZ at Y = 1
    for (int c = 0; c < 3; ++c) {
        P[0][c] = xy[c][0] / xy[c][1];
        P[1][c] = 1.0;
        P[2][c] = (1.0 - xy[c][0] - xy[c][1]) / xy[c][1];
    }
    // Scale each column so that RGB (1, 1, 1) maps onto the white: solve P s = W (Cramer).
    auto det = [](const Mat3& m) {
        return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
               m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
               m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    };
    const double d = det(P);
    Mat3 M{};
    for (int c = 0; c < 3; ++c) {
        Mat3 Q = P;
        for (int r = 0; r < 3; ++r) {
            Q[r][c] = W[r];
        }
        const double s = det(Q) / d;
        for (int r = 0; r < 3; ++r) {
            M[r][c] = P[r][c] * s;
        }
    }
    return M;
}

Mat3 inverse(const Mat3& m) {
    const double d = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                     m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                     m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    Mat3 r{};
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            // cofactor of (j, i) over the determinant
            const int r0 = (j + 1) % 3, r1 = (j + 2) % 3, c0 = (i + 1) % 3, c1 = (i + 2) % 3;
            r[i][j] = (m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0]) / d;
        }
    }
    return r;
}

} // namespace

namespace detail {

const Color& color() {
    static const Color c = [] {
        Color k{};
        const Mat3 M = rgbToXyzMatrix(), Mi = inverse(M);
        for (int r = 0; r < 3; ++r) {
            double sum = 0.0;
            for (int j = 0; j < 3; ++j) {
                k.m[r][j] = static_cast<float>(M[r][j]);
                k.mi[r][j] = static_cast<float>(Mi[r][j]);
                sum += M[r][j];
            }
            k.white[r] = static_cast<float>(sum);
        }
        return k;
    }();
    return c;
}

float maxColorDistance() {
    static const float cmax = [] {
        const float g[3] = {0.0f, 1.0f, 0.0f}, b[3] = {0.0f, 0.0f, 1.0f};
        float lg[3], lb[3];
        rgbToLabHunt(color(), g, lg);
        rgbToLabHunt(color(), b, lb);
        return std::pow(hyab(lg, lb), kQc);
    }();
    return cmax;
}

} // namespace detail

using namespace detail; // the colour pipeline of flip_color.h

float flipCubeRoot(float x) {
    return cbrtPositive(x);
}

float flipColorError(const float ref[3], const float test[3]) {
    float a[3] = {clamp01(ref[0]), clamp01(ref[1]), clamp01(ref[2])};
    float b[3] = {clamp01(test[0]), clamp01(test[1]), clamp01(test[2])};
    float la[3], lb[3];
    rgbToLabHunt(color(), a, la);
    rgbToLabHunt(color(), b, lb);
    return remapColor(std::pow(hyab(la, lb), kQc));
}

} // namespace sandref::compare

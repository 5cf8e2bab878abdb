#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "mesh_internal.h"
#include "sandref/core/vec3.h"
#include "sandref/mesh/mesh.h"

namespace sandref {

DMat4 modelMatrix(const Transform& xf) {
    // M = T * Rz * Ry * Rx * S: scale first, then rotate about X, Y, Z (fixed axes), then move.
    const DMat4 t = glm::translate(DMat4(1.0), xf.translate);
    const DMat4 rz = glm::rotate(DMat4(1.0), glm::radians(xf.rotateDeg.z), DVec3(0.0, 0.0, 1.0));
    const DMat4 ry = glm::rotate(DMat4(1.0), glm::radians(xf.rotateDeg.y), DVec3(0.0, 1.0, 0.0));
    const DMat4 rx = glm::rotate(DMat4(1.0), glm::radians(xf.rotateDeg.x), DVec3(1.0, 0.0, 0.0));
    const DMat4 s = glm::scale(DMat4(1.0), xf.scale);
    return t * rz * ry * rx * s;
}

namespace {

// The mesh's vectors (area-weighted normal sums, tangents, transformed normals) scale with the
// model, so it tests their squared length against a far smaller threshold than the shading's
// unit vectors (kNormalizeEps, 1e-12): a small model's normals must not fall back.
constexpr double kGeometryLengthSqEps = 1e-24;

// Any unit vector orthogonal to n, preferring the +x direction (height-field convention).
DVec3 anyTangent(const DVec3& n) {
    const DVec3 t = safeNormalize(DVec3(1.0, 0.0, 0.0) - n * n.x, DVec3(0.0), kGeometryLengthSqEps);
    if (t != DVec3(0.0)) {
        return t;
    }
    return safeNormalize(DVec3(0.0, 0.0, 1.0) - n * n.z, DVec3(0.0, 0.0, 1.0),
                         kGeometryLengthSqEps);
}

} // namespace

void computeTangents(Mesh& mesh) {
    mesh.tangents.clear();
    const std::size_t n = mesh.positions.size();
    if (mesh.uvs.size() != n || mesh.normals.size() != n || n == 0) {
        return; // tangents need uvs and normals
    }
    // Per-triangle dP/du and dP/dv accumulated per vertex (area weighted by construction),
    // sequentially in index order so the sums are reproducible.
    std::vector<DVec3> dpdu(n, DVec3(0.0)), dpdv(n, DVec3(0.0));
    for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const std::uint32_t i0 = mesh.indices[t], i1 = mesh.indices[t + 1],
                            i2 = mesh.indices[t + 2];
        const DVec3 e1 = DVec3(mesh.positions[i1]) - DVec3(mesh.positions[i0]);
        const DVec3 e2 = DVec3(mesh.positions[i2]) - DVec3(mesh.positions[i0]);
        const DVec2 d1 = DVec2(mesh.uvs[i1]) - DVec2(mesh.uvs[i0]);
        const DVec2 d2 = DVec2(mesh.uvs[i2]) - DVec2(mesh.uvs[i0]);
        const double det = d1.x * d2.y - d2.x * d1.y;
        if (!(std::abs(det) > 1e-20)) {
            continue; // degenerate UV triangle: no gradient to contribute
        }
        // Solve e1 = dpdu * d1.x + dpdv * d1.y, e2 = dpdu * d2.x + dpdv * d2.y (Cramer's rule).
        const DVec3 u = (e1 * d2.y - e2 * d1.y) / det;
        const DVec3 v = (e2 * d1.x - e1 * d2.x) / det;
        for (const std::uint32_t i : {i0, i1, i2}) {
            dpdu[i] += u;
            dpdv[i] += v;
        }
    }
    mesh.tangents.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const DVec3 nn = DVec3(mesh.normals[i]);
        DVec3 t =
            safeNormalize(dpdu[i] - nn * glm::dot(nn, dpdu[i]), DVec3(0.0), kGeometryLengthSqEps);
        if (t == DVec3(0.0)) {
            t = anyTangent(nn);
        }
        // w such that B = w * cross(N, T) follows +v.
        const double w = glm::dot(glm::cross(nn, t), dpdv[i]) < 0.0 ? -1.0 : 1.0;
        mesh.tangents[i] = Vec4(Vec3(t), static_cast<float>(w));
    }
}

namespace detail {

Vec3 transformNormal(const glm::dmat3& nm, Vec3 n) {
    return Vec3(safeNormalize(nm * DVec3(n), DVec3(0.0, 1.0, 0.0), kGeometryLengthSqEps));
}

std::vector<Vec3> faceNormals(const Mesh& mesh) {
    std::vector<DVec3> sum(mesh.positions.size(), DVec3(0.0));
    for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const DVec3 p0(mesh.positions[mesh.indices[t]]);
        const DVec3 n = glm::cross(DVec3(mesh.positions[mesh.indices[t + 1]]) - p0,
                                   DVec3(mesh.positions[mesh.indices[t + 2]]) - p0);
        for (std::size_t k = 0; k < 3; ++k) {
            sum[mesh.indices[t + k]] += n; // |n| = twice the area
        }
    }
    std::vector<Vec3> out(sum.size());
    for (std::size_t i = 0; i < sum.size(); ++i) {
        out[i] = Vec3(safeNormalize(sum[i], DVec3(0.0, 1.0, 0.0), kGeometryLengthSqEps));
    }
    return out;
}

void transformMesh(Mesh& mesh, const Transform& xf) {
    transformMesh(mesh, modelMatrix(xf));
}

void transformMesh(Mesh& mesh, const DMat4& m) {
    const glm::dmat3 m3(m);
    const glm::dmat3 nm = glm::transpose(glm::inverse(m3));
    const bool mirrored = glm::determinant(m3) < 0.0;
    for (Vec3& p : mesh.positions) {
        p = Vec3(DVec3(m * DVec4(DVec3(p), 1.0)));
    }
    for (Vec3& n : mesh.normals) {
        n = transformNormal(nm, n);
    }
    for (Vec4& t : mesh.tangents) {
        const DVec3 tt = safeNormalize(m3 * DVec3(t), DVec3(1.0, 0.0, 0.0), kGeometryLengthSqEps);
        // A mirror turns cross(N, T) around while B = M*B does not: flip w to follow +v.
        t = Vec4(Vec3(tt), mirrored ? -t.w : t.w);
    }
    if (mirrored) {
        for (std::size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
            std::swap(mesh.indices[i + 1], mesh.indices[i + 2]);
        }
    }
}

} // namespace detail

} // namespace sandref

// Scene -> Geometry, FrameNeeds, TextureSet, CameraSetup.
#include <chrono>
#include <cmath>
#include <map>
#include <tuple>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <tbb/parallel_for.h>

#include "sandref/core/error.h"
#include "sandref/render/renderer.h"
#include "sandref/texture/procedural.h"
#include "sandref/texture/texture_io.h"
#include "sandref/core/parallel.h"

namespace sandref {

Geometry prepareGeometry(const Scene& scene) {
    Geometry geo;
    for (const MeshDesc& desc : scene.meshes) {
        Mesh mesh = desc.kind == MeshKind::HeightField
                        ? buildHeightField(desc.heightField, desc.transform, desc.material)
                        : loadObj(desc.objPath, desc.transform, desc.material);
        const auto base = static_cast<std::uint32_t>(geo.positions.size());
        const std::size_t n = mesh.positions.size();
        if (geo.positions.size() + n > 0xFFFFFFF0u) {
            throw InputError(scene.file + ": meshes: more than 2^32 vertices in total");
        }
        geo.positions.insert(geo.positions.end(), mesh.positions.begin(), mesh.positions.end());
        if (mesh.normals.size() == n) {
            geo.normals.insert(geo.normals.end(), mesh.normals.begin(), mesh.normals.end());
        } else {
            geo.normals.resize(geo.positions.size(), Vec3{0.0f, 1.0f, 0.0f});
        }
        if (mesh.tangents.size() == n) {
            geo.tangents.insert(geo.tangents.end(), mesh.tangents.begin(), mesh.tangents.end());
        } else {
            geo.tangents.resize(geo.positions.size(), Vec4{0.0f}); // w = 0 marks "no frame"
        }
        if (mesh.uvs.size() == n) {
            geo.uvs.insert(geo.uvs.end(), mesh.uvs.begin(), mesh.uvs.end());
        } else {
            geo.uvs.resize(geo.positions.size(), Vec2{0.0f});
        }
        raster::DrawRange draw;
        draw.firstTriangle = static_cast<std::uint32_t>(geo.triangleCount());
        draw.triangleCount = static_cast<std::uint32_t>(mesh.triangleCount());
        draw.cull = scene.materials[static_cast<std::size_t>(desc.material)].twoSided
                        ? raster::CullMode::None
                        : raster::CullMode::Back;
        geo.indices.reserve(geo.indices.size() + mesh.indices.size());
        for (std::uint32_t idx : mesh.indices) {
            geo.indices.push_back(base + idx);
        }
        geo.triangleMaterial.insert(geo.triangleMaterial.end(), mesh.triangleCount(),
                                    static_cast<std::uint16_t>(desc.material));
        geo.draws.push_back(draw);
    }
    return geo;
}

FrameNeeds analyseNeeds(const Scene& scene) {
    FrameNeeds needs;
    const auto on = [&](ELayer l) { return scene.layerEnabled(l); };
    bool anySparkle = false;
    for (const Material& m : scene.materials) {
        ShadingParams p = m.shading;
        p.glint.enabled = p.glint.enabled && on(ELayer::Glint);
        p.ocean.enabled = p.ocean.enabled && on(ELayer::Ocean);
        p.sparkle.enabled = p.sparkle.enabled && on(ELayer::Sparkle);
        p.rim.enabled = p.rim.enabled && on(ELayer::Rim);
        p.diffuse.enabled = p.diffuse.enabled && on(ELayer::Diffuse);
        needs.shading.push_back(p);
        needs.layer[static_cast<int>(ELayer::Diffuse)] |= p.diffuse.enabled;
        if (p.sand) {
            needs.layer[static_cast<int>(ELayer::Glint)] |= p.glint.enabled;
            needs.layer[static_cast<int>(ELayer::Ocean)] |= p.ocean.enabled;
            needs.layer[static_cast<int>(ELayer::Sparkle)] |= p.sparkle.enabled;
            needs.layer[static_cast<int>(ELayer::Rim)] |= p.rim.enabled;
            anySparkle |= p.sparkle.enabled;
        }
    }
    GBufferLayout& l = needs.gbuffer;
    l.normal = true;
    l.albedo = true;
    l.viewDepth = scene.outputWanted(EOutput::Depth);
    l.geoNormal = scene.outputWanted(EOutput::Normal);
    l.roughness = scene.outputWanted(EOutput::Roughness) ||
                  std::any_of(scene.materials.begin(), scene.materials.end(), [](const Material& m) {
                      return m.shading.diffuse.model == DiffuseModel::OrenNayar ||
                             m.shading.diffuse.model == DiffuseModel::OrenNayarContrast;
                  });
    l.metalness = scene.outputWanted(EOutput::Metalness);
    l.uv = scene.outputWanted(EOutput::UV);
    l.sparkle = anySparkle;
    l.position = false; // the lighting pass reconstructs P from depth (spec 2)
    return needs;
}

namespace {

template <typename P, typename Make>
const Texture* shared(std::vector<std::pair<P, const Texture*>>& cache, TextureSet& set,
                      const P& params, Make make) {
    for (const auto& [p, t] : cache) {
        if (p == params) {
            return t;
        }
    }
    set.owned.push_back(std::make_unique<Texture>(make(params)));
    cache.emplace_back(params, set.owned.back().get());
    return set.owned.back().get();
}

} // namespace

TextureSet prepareTextures(const Scene& scene, const FrameNeeds& needs) {
    const auto t0 = std::chrono::steady_clock::now();
    TextureSet set;
    std::vector<std::pair<GlitterMapParams, const Texture*>> glitter;
    std::vector<std::pair<SparkleMapParams, const Texture*>> sparkle;
    std::vector<std::pair<DetailMapParams, const Texture*>> detail;
    std::vector<std::pair<std::tuple<std::string, ColorSpace, bool>, const Texture*>> files;
    const auto fromFile = [&](const TextureFile& f, bool mips) {
        return shared(files, set, std::make_tuple(f.path, f.colorSpace, mips), [](const auto& k) {
            return loadTextureFile(std::get<0>(k), std::get<1>(k), std::get<2>(k));
        });
    };
    const auto mipsFor = [](const SamplerDesc& sd) { return sd.filter == Filter::Trilinear; };
    for (std::size_t i = 0; i < scene.materials.size(); ++i) {
        const Material& m = scene.materials[i];
        const ShadingParams& p = needs.shading[i];
        MaterialTextures mt;
        if (m.albedoTexture) {
            mt.albedo = fromFile(*m.albedoTexture, mipsFor(m.albedoTexture->sampler));
        }
        // The glitter normal map belongs to the glint layer (spec 5: glints are the glitter
        // normals): with glint off it is neither generated nor applied. Detail maps follow the
        // material's detail block, the sparkle map the sparkle layer.
        if (p.sand && p.glint.enabled && m.glitter.enabled && m.glitter.strength > 0.0f) {
            mt.glitter = m.glitter.file ? fromFile(*m.glitter.file, mipsFor(m.glitter.sampler))
                                        : shared(glitter, set, m.glitter.map, makeGlitterMap);
        }
        if (p.sand && m.detail.enabled && m.detail.strength > 0.0f) {
            const bool mips = mipsFor(m.detail.sampler);
            mt.wavy = m.detail.wavyFile ? fromFile(*m.detail.wavyFile, mips)
                                        : shared(detail, set, m.detail.wavy, makeDetailMap);
            mt.small = m.detail.smallFile ? fromFile(*m.detail.smallFile, mips)
                                          : shared(detail, set, m.detail.small, makeDetailMap);
        }
        if (p.sand && p.sparkle.enabled) {
            mt.sparkle = m.sparkleMap.file
                             ? fromFile(*m.sparkleMap.file, mipsFor(m.sparkleMap.sampler))
                             : shared(sparkle, set, m.sparkleMap.map, makeSparkleMap);
        }
        set.perMaterial.push_back(mt);
    }
    set.generateMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return set;
}

CameraSetup makeCameraSetup(const Camera& camera, int width, int height) {
    CameraSetup cs;
    cs.width = width;
    cs.height = height;
    cs.view = glm::lookAtRH(camera.eye, camera.target, camera.up);
    const double aspect = static_cast<double>(width) / static_cast<double>(height);
    cs.proj = glm::perspectiveRH_NO(glm::radians(camera.fovYDeg), aspect, camera.near, camera.far);
    cs.viewProj = cs.proj * cs.view;
    cs.invViewProjF = Mat4(glm::inverse(cs.viewProj));
    cs.eye = Vec3(camera.eye);
    cs.forward = Vec3(glm::normalize(camera.target - camera.eye));
    return cs;
}

std::vector<Vec4> transformVertices(const Geometry& geo, const CameraSetup& cam) {
    std::vector<Vec4> clip(geo.positions.size());
    parallelFor(tbb::blocked_range<std::size_t>(0, clip.size(), 16384),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t i = r.begin(); i != r.end(); ++i) {
                              clip[i] = Vec4(cam.viewProj * DVec4(DVec3(geo.positions[i]), 1.0));
                          }
                      });
    return clip;
}

} // namespace sandref

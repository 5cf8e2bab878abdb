// Scene -> TextureSet and CameraSetup (passes/frame.h, passes/camera.h).
#include <cmath>
#include <map>
#include <tuple>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <tbb/parallel_for.h>

#include "sandref/core/error.h"
#include "sandref/core/parallel.h"
#include "sandref/passes/camera.h"
#include "sandref/passes/frame.h"
#include "sandref/texture/procedural.h"
#include "sandref/texture/texture_io.h"

namespace sandref {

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
        // The glitter normal map belongs to the glint layer (spec §5: glints are the glitter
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
    return set;
}

CameraSetup makeCameraSetup(const Camera& camera, int width, int height, DVec2 jitter) {
    CameraSetup cs;
    cs.width = width;
    cs.height = height;
    cs.view = glm::lookAtRH(camera.eye, camera.target, camera.up);
    const double aspect = static_cast<double>(width) / static_cast<double>(height);
    cs.proj = glm::perspectiveRH_NO(glm::radians(camera.fovYDeg), aspect, camera.near, camera.far);
    if (jitter.x != 0.0 || jitter.y != 0.0) {
        DMat4 shift{1.0};
        shift[3][0] = -2.0 * jitter.x / width;
        shift[3][1] = 2.0 * jitter.y / height;
        cs.proj = shift * cs.proj;
    }
    cs.viewProj = cs.proj * cs.view;
    cs.invViewProj = glm::inverse(cs.viewProj);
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

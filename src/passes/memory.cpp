#include "sandref/passes/memory.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <system_error>

#include <unistd.h>

#include "sandref/core/error.h"
#include "sandref/image/image_files.h"
#include "sandref/image/image_read.h"
#include "sandref/texture/texture_io.h"

namespace sandref {

namespace {

constexpr std::uint64_t kFloat = sizeof(float);

// Floats per pixel of the G-buffer planes GBuffer::allocate() creates for `l`.
std::uint64_t gbufferFloats(const GBufferLayout& l) {
    std::uint64_t n = 0;
    const GBuffer none;
    GBuffer::forEachFloatPlane(
        none, l,
        [&n](const Buffer<float>&, bool on, std::size_t comps, float) { n += on ? comps : 0; });
    return n;
}

// Every level of a square power-of-two map with mips: at most 4/3 of level 0.
std::uint64_t mapBytes(std::uint64_t side, std::uint64_t bytesPerTexel, bool mips) {
    const std::uint64_t level0 = side * side * bytesPerTexel;
    return mips ? level0 + level0 / 3 + bytesPerTexel : level0;
}

// A texture file as its header describes it, stored as RGBA (8-bit or float per channel); the
// largest one so far is kept in `m` for checkMemory to name.
std::uint64_t fileTextureBytes(const TextureFile& f, MemoryEstimate& m) {
    ImageFileInfo s;
    if (!readTextureFileInfo(f.path, s).empty()) {
        return 0; // the loader reports unreadable files with its own message
    }
    const std::uint64_t texel = s.stored == SampleType::UInt8 ? 4 : 4 * kFloat;
    const std::uint64_t w = static_cast<std::uint64_t>(std::max(0, s.width));
    const std::uint64_t h = static_cast<std::uint64_t>(std::max(0, s.height));
    const std::uint64_t bytes = w * h * texel * 4 / 3 + texel;
    if (bytes > m.largestTexture.bytes) {
        m.largestTexture = {f.path, s.width, s.height, bytes};
    }
    return bytes;
}

// An OBJ file of B bytes holds at most B/6 vertices ("v 0 0 0\n" is 8 bytes, "f 1 2 3" makes one
// triangle per 8 bytes); each vertex costs ~84 bytes across the pipeline's arrays and each
// triangle ~100 (indices, material, set-up plane equations).
std::uint64_t objBound(const std::string& path) {
    std::error_code ec;
    const std::uintmax_t bytes = std::filesystem::file_size(path, ec);
    if (ec) {
        return 0;
    }
    return static_cast<std::uint64_t>(bytes) / 8 * (84 + 100);
}

// A glTF file of B bytes holds at most B/12 vertices (a float32 position each) and B/6 triangles
// (three 16-bit indices); buffers in separate files are not counted (an estimate, like the rest).
std::uint64_t gltfBound(const std::string& path) {
    std::error_code ec;
    const std::uintmax_t bytes = std::filesystem::file_size(path, ec);
    if (ec) {
        return 0;
    }
    return static_cast<std::uint64_t>(bytes) / 12 * 84 +
           static_cast<std::uint64_t>(bytes) / 6 * 100;
}

} // namespace

MemoryEstimate estimateMemory(const Scene& scene, const FrameNeeds& needs) {
    MemoryEstimate m;
    const std::uint64_t px = static_cast<std::uint64_t>(scene.render.width) *
                             static_cast<std::uint64_t>(scene.render.height);
    m.gbuffer = px * (gbufferFloats(needs.gbuffer) * kFloat + sizeof(std::uint16_t));
    std::uint64_t layerFloats =
        scene.outputWanted(Output::Position) || needs.positionPlane ? 4 + 3 : 4;
    for (std::size_t l = 0; l < needs.layer.size(); ++l) {
        if ((scene.outputWanted(Output::Layers) && needs.layer[l]) || needs.layerPlane[l]) {
            layerFloats += 3;
        }
    }
    m.layers = px * layerFloats * kFloat;
    m.raster = px * (kFloat + sizeof(std::uint32_t));
    // Supersampling and the double pipeline add beauty and layers into double sums; only
    // supersampling rasterizes a second visibility buffer. The double pipeline's per-thread
    // tile buffers (a tile of G-buffer and layers in double) are below a megabyte each.
    const bool doublePrecision = scene.render.precision == Precision::Double;
    if (scene.render.samplesPerPixel > 1 || doublePrecision) {
        const std::uint64_t summed = layerFloats - (scene.outputWanted(Output::Position) ? 3 : 0);
        m.accumulation =
            px * summed * sizeof(double) + (scene.render.samplesPerPixel > 1 ? m.raster : 0);
    }
    // beauty RGB copy + display + (bloom: bright, tmp, bloom) + the 8-bit image
    const std::uint64_t postFloats = 6 + (scene.render.compose.bloom.enabled ? 9 : 0);
    m.post = px * (postFloats * kFloat + 3);
    // At most every channel: beauty, Z, N, albedo, roughness, metalness, uv, Nshade, the layers,
    // windowDepth, P, materialId, sparkleValue, sandMask, compose.
    std::uint64_t channels = 4 + 1 + 3 + 3 + 1 + 1 + 2 + 3 + 5 * 3 + 1 + 3 + 1 + 1 + 1 + 3;
    // OpenEXR compresses straight from the planes; it holds a few 16-row blocks of every channel
    // (uncompressed and compressed) per thread in flight.
    m.output = static_cast<std::uint64_t>(scene.render.width) * 16 * 4 * channels * kFloat;
    for (const MeshDesc& d : scene.meshes) {
        if (d.kind == MeshKind::HeightField) {
            const std::uint64_t verts = static_cast<std::uint64_t>(d.heightField.resX + 1) *
                                        static_cast<std::uint64_t>(d.heightField.resZ + 1);
            const std::uint64_t tris = 2ull * static_cast<std::uint64_t>(d.heightField.resX) *
                                       static_cast<std::uint64_t>(d.heightField.resZ);
            m.geometry += verts * 84 + tris * 100;
        } else if (d.kind == MeshKind::Gltf) {
            m.geometry += gltfBound(d.gltfPath);
        } else {
            m.geometry += objBound(d.objPath);
        }
    }
    for (std::size_t i = 0; i < scene.materials.size(); ++i) {
        const Material& mat = scene.materials[i];
        const ShadingParams& p = needs.shading[i];
        if (mat.albedoTexture) {
            m.textures += fileTextureBytes(*mat.albedoTexture, m);
        }
        if (p.sand && p.glint.enabled && mat.glitter.enabled && mat.glitter.strength > 0.0f) {
            m.textures += mat.glitter.file
                              ? fileTextureBytes(*mat.glitter.file, m)
                              : mapBytes(static_cast<std::uint64_t>(mat.glitter.map.size), 8, true);
        }
        if (p.sand && mat.detail.enabled && mat.detail.strength > 0.0f) {
            m.textures += mat.detail.wavyFile
                              ? fileTextureBytes(*mat.detail.wavyFile, m)
                              : mapBytes(static_cast<std::uint64_t>(mat.detail.wavy.size), 4, true);
            m.textures +=
                mat.detail.smallFile
                    ? fileTextureBytes(*mat.detail.smallFile, m)
                    : mapBytes(static_cast<std::uint64_t>(mat.detail.small.size), 4, true);
        }
        if (p.sand && p.sparkle.enabled) {
            m.textures +=
                mat.sparkleMap.file
                    ? fileTextureBytes(*mat.sparkleMap.file, m)
                    : mapBytes(static_cast<std::uint64_t>(mat.sparkleMap.map.size), 1, true);
        }
    }
    return m;
}

std::uint64_t defaultMemoryLimit() noexcept {
    const long pages = ::sysconf(_SC_PHYS_PAGES);
    const long page = ::sysconf(_SC_PAGESIZE);
    if (pages <= 0 || page <= 0) {
        return 8ull << 30;
    }
    return static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page) / 4 * 3;
}

std::uint64_t parseMemorySize(const std::string& text, const std::string& option) {
    const std::string bad = option + ": expected a size like 512M, 8G or a number of bytes (got '" +
                            text.substr(0, 64) + "')";
    if (text.empty() || text.size() > 32) {
        throw InputError(bad);
    }
    std::size_t used = 0;
    double v = 0.0;
    try {
        v = std::stod(text, &used);
    } catch (const std::exception&) {
        throw InputError(bad);
    }
    std::string unit = text.substr(used);
    if (!unit.empty() && (unit.back() == 'B' || unit.back() == 'b')) {
        unit.pop_back();
        if (!unit.empty() && (unit.back() == 'i')) {
            unit.pop_back();
        }
    }
    double scale = 1.0;
    if (unit.size() == 1) {
        switch (unit[0]) {
        case 'k':
        case 'K': scale = 1024.0; break;
        case 'm':
        case 'M': scale = 1024.0 * 1024.0; break;
        case 'g':
        case 'G': scale = 1024.0 * 1024.0 * 1024.0; break;
        case 't':
        case 'T': scale = 1024.0 * 1024.0 * 1024.0 * 1024.0; break;
        default: throw InputError(bad);
        }
    } else if (!unit.empty()) {
        throw InputError(bad);
    }
    const double bytes = v * scale;
    if (!std::isfinite(bytes) || !(bytes >= 1.0) || bytes > 1152921504606846976.0) {
        throw InputError(bad);
    }
    return static_cast<std::uint64_t>(bytes);
}

std::string formatBytes(std::uint64_t bytes) {
    char buf[64];
    const double b = static_cast<double>(bytes);
    if (b >= 1024.0 * 1024.0 * 1024.0) {
        std::snprintf(buf, sizeof buf, "%.1f GiB", b / (1024.0 * 1024.0 * 1024.0));
    } else if (b >= 1024.0 * 1024.0) {
        std::snprintf(buf, sizeof buf, "%.1f MiB", b / (1024.0 * 1024.0));
    } else if (b >= 1024.0) {
        std::snprintf(buf, sizeof buf, "%.1f KiB", b / 1024.0);
    } else {
        std::snprintf(buf, sizeof buf, "%llu B", static_cast<unsigned long long>(bytes));
    }
    return buf;
}

void checkMemory(const Scene& scene, const MemoryEstimate& e, std::uint64_t limit,
                 const std::string& limitSource) {
    if (e.total() <= limit) {
        return;
    }
    // A texture file that asks for most of it is named first: its header is what to fix.
    const MemoryEstimate::TextureFileSize& t = e.largestTexture;
    const std::string who = t.bytes > 0 && 2 * t.bytes > e.total()
                                ? t.path + ": the texture's header asks for " +
                                      std::to_string(t.width) + "x" + std::to_string(t.height) +
                                      " texels, about " + formatBytes(t.bytes) + "; " + scene.file +
                                      ": the render"
                                : scene.file + ": the render";
    throw InputError(who + " needs about " + formatBytes(e.total()) + " (gbuffer " +
                     formatBytes(e.gbuffer) + ", layers " + formatBytes(e.layers) + ", raster " +
                     formatBytes(e.raster) + ", post " + formatBytes(e.post) + ", geometry " +
                     formatBytes(e.geometry) + ", textures " + formatBytes(e.textures) +
                     (e.accumulation > 0 ? ", sample sums " + formatBytes(e.accumulation) : "") +
                     "), more than the memory limit " + formatBytes(limit) + " (" + limitSource +
                     ")");
}

} // namespace sandref

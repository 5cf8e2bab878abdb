// Texture upload and sampler objects (gl/textures.h; docs/gpu-porting.md §3).
#include "sandref/gl/textures.h"

#include <algorithm>
#include <cstdio>

#include <epoxy/gl.h>

#include "sandref/core/error.h"
#include "sandref/gl/context.h"

namespace sandref::gl {

namespace {

struct GlFormat {
    GLenum internal, format, type;
};

GlFormat glFormatOf(const Texture& t) {
    switch (t.format) {
    case TexelFormat::R8: return {GL_R8, GL_RED, GL_UNSIGNED_BYTE};
    case TexelFormat::RGBA8:
        return {t.colorSpace == ColorSpace::SRGB ? GLenum(GL_SRGB8_ALPHA8) : GLenum(GL_RGBA8),
                GL_RGBA, GL_UNSIGNED_BYTE};
    // RGBA16 texels are little-endian uint16, the host order of every supported machine.
    case TexelFormat::RGBA16: return {GL_RGBA16, GL_RGBA, GL_UNSIGNED_SHORT};
    case TexelFormat::RGBA32F: return {GL_RGBA32F, GL_RGBA, GL_FLOAT};
    }
    return {GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE};
}

GLint glWrap(Wrap w) {
    switch (w) {
    case Wrap::Repeat: return GL_REPEAT;
    case Wrap::ClampToEdge: return GL_CLAMP_TO_EDGE;
    case Wrap::MirroredRepeat: return GL_MIRRORED_REPEAT;
    }
    return GL_REPEAT;
}

std::string hex64(std::uint64_t v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "0x%016llx", static_cast<unsigned long long>(v));
    return buf;
}

} // namespace

GpuTextureSet::~GpuTextureSet() {
    for (const GpuTexture& t : mTextures) {
        glDeleteTextures(1, &t.name);
    }
}

void GpuTextureSet::upload(const TextureSet& set) {
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1); // R8 rows of any width
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    for (const auto& owned : set.owned) {
        const Texture& tex = *owned;
        if (tex.levels.empty()) {
            continue;
        }
        const GlFormat f = glFormatOf(tex);
        GpuTexture g;
        g.source = &tex;
        g.levels = static_cast<int>(tex.levels.size());
        glCreateTextures(GL_TEXTURE_2D, 1, &g.name);
        mTextures.push_back(g);
        glTextureStorage2D(g.name, g.levels, f.internal, tex.levels[0].width, tex.levels[0].height);
        // Every level of the texture module's chain, as stored: texture row 0 is v in
        // [0, 1/H), the first row glTexSubImage2D takes (an export's files hold these rows
        // reversed, docs/gpu-porting.md §3). The driver never builds mips.
        for (int l = 0; l < g.levels; ++l) {
            const TextureLevel& lv = tex.levels[static_cast<std::size_t>(l)];
            glTextureSubImage2D(g.name, l, 0, 0, lv.width, lv.height, f.format, f.type,
                                lv.bytes.data());
        }
        glTextureParameteri(g.name, GL_TEXTURE_BASE_LEVEL, 0);
        glTextureParameteri(g.name, GL_TEXTURE_MAX_LEVEL, g.levels - 1);
        checkGl(("uploading texture " + tex.name).c_str());
        // What the GPU holds, level by level, against the manifest's checksums.
        for (int l = 0; l < g.levels; ++l) {
            const std::uint64_t want = fnv1a64(tex.levels[static_cast<std::size_t>(l)].bytes);
            const std::uint64_t got = fnv1a64(readBackLevel(g, l));
            if (got != want) {
                throw RenderError("texture " + tex.name + " level " + std::to_string(l) +
                                  ": the uploaded texels have checksum " + hex64(got) +
                                  ", the manifest gives " + hex64(want));
            }
        }
    }
}

unsigned GpuTextureSet::nameOf(const Texture* t) const noexcept {
    for (const GpuTexture& g : mTextures) {
        if (g.source == t) {
            return g.name;
        }
    }
    return 0;
}

std::vector<std::uint8_t> readBackLevel(const GpuTexture& t, int level) {
    const TextureLevel& lv = t.source->levels[static_cast<std::size_t>(level)];
    const GlFormat f = glFormatOf(*t.source);
    std::vector<std::uint8_t> out(lv.bytes.size());
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTextureImage(t.name, level, f.format, f.type, static_cast<GLsizei>(out.size()),
                      out.data());
    checkGl("reading back a texture level");
    return out;
}

unsigned makeSampler(const SamplerDesc& s, bool hasMips, int deviceMaxAniso) {
    GLuint name = 0;
    glCreateSamplers(1, &name);
    glSamplerParameteri(name, GL_TEXTURE_WRAP_S, glWrap(s.wrapU));
    glSamplerParameteri(name, GL_TEXTURE_WRAP_T, glWrap(s.wrapV));
    GLint minF = GL_NEAREST, magF = GL_NEAREST;
    switch (s.filter) {
    case Filter::Nearest:
    case Filter::NearestLod0: break; // NearestLod0 is a texelFetch (spec §9.4)
    case Filter::Bilinear: minF = magF = GL_LINEAR; break;
    case Filter::Trilinear:
        minF = hasMips ? GL_LINEAR_MIPMAP_LINEAR : GL_LINEAR;
        magF = GL_LINEAR;
        break;
    }
    glSamplerParameteri(name, GL_TEXTURE_MIN_FILTER, minF);
    glSamplerParameteri(name, GL_TEXTURE_MAG_FILTER, magF);
    glSamplerParameterf(name, GL_TEXTURE_LOD_BIAS, s.lodBias);
    // Anisotropy only where the reference applies it: trilinear lookups, maxAniso in [1, 16]
    // (raster spec §4.10), within the device's limit.
    const int aniso =
        s.filter == Filter::Trilinear ? std::clamp(std::min(s.maxAniso, deviceMaxAniso), 1, 16) : 1;
    glSamplerParameterf(name, GL_TEXTURE_MAX_ANISOTROPY, static_cast<float>(aniso));
    checkGl("creating a sampler");
    return name;
}

} // namespace sandref::gl

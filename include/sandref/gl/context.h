// A headless OpenGL 4.5 core context: EGL's surfaceless platform (EGL_MESA_platform_surfaceless
// through eglGetPlatformDisplayEXT), a context created without a config
// (EGL_KHR_no_config_context) and made current without a surface; every pass renders into
// framebuffer objects. GL and EGL entry points come from libepoxy.
#pragma once

#include <array>
#include <stdexcept>
#include <string>

namespace sandref::gl {

// EGL or a GL 4.5 core context could not be started (no driver, no surfaceless platform, an
// extension missing). The message is one line saying which step failed.
class GlUnavailable : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// What the context reports about itself.
struct ContextInfo {
    std::string vendor, renderer, version;
    int maxAnisotropy = 1;
    int maxDrawBuffers = 0;
};

// One context, current on the constructing thread until destruction. Not copyable.
class Context {
public:
    Context(); // throws GlUnavailable
    ~Context();
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;

    [[nodiscard]] const ContextInfo& info() const noexcept { return mInfo; }

    // The GL program `index` (src/gl/gl_internal.h, Program), compiled and linked on first use
    // and kept until the context ends, so later frames pay no shader compilation.
    [[nodiscard]] unsigned program(int index) const;

private:
    void* mDisplay = nullptr;
    void* mContext = nullptr;
    ContextInfo mInfo;
    mutable std::array<unsigned, 4> mPrograms{};
};

// Throws RenderError "<what>: GL error 0x...." when glGetError reports one.
void checkGl(const char* what);

} // namespace sandref::gl

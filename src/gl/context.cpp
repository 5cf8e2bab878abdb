// The headless EGL context (gl/context.h).
#include "sandref/gl/context.h"

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <dlfcn.h>
#include <link.h>

#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include "gl_internal.h"
#include "sandref/core/error.h"

namespace sandref::gl {

namespace {

bool hasExtension(const char* list, const char* name) {
    if (list == nullptr) {
        return false;
    }
    const std::size_t n = std::strlen(name);
    for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n) {
        const bool startOk = p == list || p[-1] == ' ';
        const bool endOk = p[n] == ' ' || p[n] == '\0';
        if (startOk && endOk) {
            return true;
        }
    }
    return false;
}

std::string eglErrorText() {
    char buf[32];
    std::snprintf(buf, sizeof buf, "EGL error 0x%04x", static_cast<unsigned>(eglGetError()));
    return buf;
}

} // namespace

void checkGl(const char* what) {
    const GLenum e = glGetError();
    if (e != GL_NO_ERROR) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "GL error 0x%04x", static_cast<unsigned>(e));
        throw RenderError(std::string(what) + ": " + buf);
    }
}

namespace {

// Keeps every shared object loaded now (the EGL vendor library and the driver it opened
// included) mapped until the process ends. A driver unloaded by eglTerminate leaves the
// allocations it never frees without a module name, and a leak checker can then neither
// attribute nor suppress them (docs/gl-port.md, "Tests"). The handles are kept on purpose.
void pinLoadedObjects() {
    std::vector<std::string> names;
    dl_iterate_phdr(
        [](dl_phdr_info* info, std::size_t, void* out) -> int {
            if (info->dlpi_name != nullptr && info->dlpi_name[0] != '\0') {
                static_cast<std::vector<std::string>*>(out)->emplace_back(info->dlpi_name);
            }
            return 0;
        },
        &names);
    for (const std::string& n : names) {
        (void)dlopen(n.c_str(), RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE);
    }
}

} // namespace

Context::Context() {
    // Client extensions: the platform display entry point and the surfaceless platform.
    const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!hasExtension(client, "EGL_EXT_platform_base") ||
        !hasExtension(client, "EGL_MESA_platform_surfaceless")) {
        throw GlUnavailable("EGL: no surfaceless platform (EGL_MESA_platform_surfaceless through "
                            "EGL_EXT_platform_base is not offered)");
    }
    EGLDisplay dpy =
        eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (dpy == EGL_NO_DISPLAY) {
        throw GlUnavailable("EGL: eglGetPlatformDisplayEXT(surfaceless) failed: " + eglErrorText());
    }
    EGLint major = 0, minor = 0;
    if (!eglInitialize(dpy, &major, &minor)) {
        throw GlUnavailable("EGL: eglInitialize failed on the surfaceless display: " +
                            eglErrorText());
    }
    mDisplay = dpy;
    const char* ext = eglQueryString(dpy, EGL_EXTENSIONS);
    const auto fail = [&](const std::string& why) {
        eglTerminate(dpy);
        mDisplay = nullptr;
        throw GlUnavailable(why);
    };
    if (!hasExtension(ext, "EGL_KHR_no_config_context") ||
        !hasExtension(ext, "EGL_KHR_surfaceless_context") ||
        !hasExtension(ext, "EGL_KHR_create_context")) {
        fail("EGL: the surfaceless display lacks EGL_KHR_no_config_context, "
             "EGL_KHR_surfaceless_context or EGL_KHR_create_context");
    }
    if (!eglBindAPI(EGL_OPENGL_API)) {
        fail("EGL: eglBindAPI(EGL_OPENGL_API) failed: " + eglErrorText());
    }
    const EGLint attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                              4,
                              EGL_CONTEXT_MINOR_VERSION,
                              5,
                              EGL_CONTEXT_OPENGL_PROFILE_MASK,
                              EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                              EGL_NONE};
    EGLContext ctx = eglCreateContext(dpy, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attribs);
    if (ctx == EGL_NO_CONTEXT) {
        fail("EGL: no OpenGL 4.5 core context: " + eglErrorText());
    }
    if (!eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx)) {
        eglDestroyContext(dpy, ctx);
        fail("EGL: eglMakeCurrent without a surface failed: " + eglErrorText());
    }
    mContext = ctx;
    if (epoxy_gl_version() < 45) {
        eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        eglDestroyContext(dpy, ctx);
        mContext = nullptr;
        fail("GL: the context reports version " + std::to_string(epoxy_gl_version() / 10) + "." +
             std::to_string(epoxy_gl_version() % 10) + ", not 4.5");
    }
    const auto str = [](GLenum e) {
        const auto* s = reinterpret_cast<const char*>(glGetString(e));
        return std::string(s != nullptr ? s : "");
    };
    mInfo.vendor = str(GL_VENDOR);
    mInfo.renderer = str(GL_RENDERER);
    mInfo.version = str(GL_VERSION);
    GLfloat aniso = 1.0f;
    glGetFloatv(GL_MAX_TEXTURE_MAX_ANISOTROPY, &aniso);
    mInfo.maxAnisotropy = static_cast<int>(aniso);
    glGetIntegerv(GL_MAX_DRAW_BUFFERS, &mInfo.maxDrawBuffers);
    glGetError(); // an unknown enum on an old driver is not an error of ours
    pinLoadedObjects();
}

unsigned Context::program(int index) const {
    unsigned& p = mPrograms.at(static_cast<std::size_t>(index));
    if (p == 0) {
        p = buildProgram(static_cast<Program>(index));
    }
    return p;
}

Context::~Context() {
    for (unsigned p : mPrograms) {
        if (p != 0) {
            glDeleteProgram(p);
        }
    }
    if (mDisplay != nullptr) {
        eglMakeCurrent(mDisplay, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        if (mContext != nullptr) {
            eglDestroyContext(mDisplay, mContext);
        }
        eglTerminate(mDisplay);
    }
}

} // namespace sandref::gl

// Shader programs of the GL port, built from the GLSL files of shaders/ embedded at build time.
#pragma once

namespace sandref::gl {

// Compiles "#version 450 core" + shaders/common.glsl + the stage file for each stage and links
// them; throws RenderError with the compiler's log on failure.
// Context::program caches them by index.
enum class Program { Geometry, Lighting, Bloom, Compose };
[[nodiscard]] unsigned buildProgram(Program p);

} // namespace sandref::gl

// Image files written through OpenImageIO with every byte checked (docs/reliability.md).
//
// OpenImageIO's own file output does not report every failed write or close, so a full disk can
// leave a truncated file that looks written. Here the encoder writes through a proxy that sends
// each block to the file with write(2), remembers the first error, and the file is fsync'd and
// closed with its result checked.
#pragma once

#include <functional>
#include <string>

#include <OpenImageIO/imageio.h>

namespace sandref {

// Creates `path` (the format follows its extension), opens an encoder on it with `spec`, runs
// `body(out)` (which writes the pixels and returns false on an encoder error), then closes the
// encoder and the file. Throws RenderError "<display>: cannot write <what>: <reason>", where
// reason is the encoder's message or the system's (e.g. "No space left on device").
void writeImageChecked(const std::string& path, const std::string& display, const char* what,
                       const OIIO::ImageSpec& spec,
                       const std::function<bool(OIIO::ImageOutput& out)>& body);

} // namespace sandref

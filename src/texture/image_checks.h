// The hostile-file checks of texture loading (texture_io.cpp): what is checked before a library
// sees a texture file, the size checks run on its header, and the capture of what the
// libraries print, so that a bad file gives one line naming it (docs/reliability.md).
#pragma once

#include <cstdint>
#include <mutex>
#include <string>

#include "sandref/image/image_read.h"

namespace sandref::detail {

// Throws InputError "<path>: cannot read texture: <why>".
[[noreturn]] void failTextureFile(const std::string& path, const std::string& why);

// What the libraries said, as one line: OpenImageIO's message lines, then any line a library
// printed to stderr that does not repeat them (libpng prints "libpng error: X" itself, and
// OpenImageIO reports "PNG read error: X" as well), joined with "; ", control characters
// replaced, at most about 1000 characters.
std::string libraryMessage(const std::string& reported, const std::string& printed);

// Redirects file descriptor 2 into an anonymous memory file while a library decodes an image,
// so that messages a library prints itself (libpng's default error handler writes to stderr
// even when OpenImageIO reports the same error) end up in sandref's one error line instead.
// Captures are serialised by a mutex; output of other threads during the short window would
// be captured too (textures are loaded one at a time, before rendering starts). Sanitizer
// reports keep going to the real stderr. If any step fails, nothing is redirected.
class StderrCapture {
public:
    StderrCapture();
    StderrCapture(const StderrCapture&) = delete;
    StderrCapture& operator=(const StderrCapture&) = delete;
    ~StderrCapture() { (void)finish(); }

    // Restores stderr and returns what was written to it (at most 64 KiB).
    std::string finish();

private:
    static std::mutex& mutex();
    static void setSanitizerReportFd(int fd);
    std::unique_lock<std::mutex> lock_;
    int saved_ = -1, sink_ = -1;
};

// Checks done before any library sees the file: it exists, is a non-empty regular file with a
// supported extension, a PNG (by its signature, whatever the name) is complete up to its IEND
// chunk, and an OpenEXR header declares no attribute larger than the file and sizes that fit
// it (checkExrSizes).
[[nodiscard]] std::uintmax_t checkTextureFile(const std::string& path);

// The OpenImageIO reader's size checks, run on the header before any pixel is decoded: a
// non-empty 2D image, at most 16384 texels on a side, and no more samples than a file of its
// size can hold. How much memory the texels take is not judged here: the memory preflight
// (passes/memory.h, --max-memory) refuses what does not fit, naming the texture.
[[nodiscard]] std::string checkTextureHeader(const ImageFileInfo& info, std::uintmax_t fileBytes);

} // namespace sandref::detail

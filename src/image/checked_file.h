// A file written with every byte checked (docs/reliability.md): each block goes to the file with
// pwrite(2), the first error is remembered, and the file is fsync'd and closed with its result
// checked, so a full disk or a file-size limit can never leave a truncated file that looks
// written. The EXR and PNG encoders of image_files.cpp write through it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace sandref::detail {

class CheckedFile {
public:
    // Creates (or truncates) `path`; on failure error() is the system's errno.
    explicit CheckedFile(const std::string& path);
    ~CheckedFile();
    CheckedFile(const CheckedFile&) = delete;
    CheckedFile& operator=(const CheckedFile&) = delete;

    // Writes `size` bytes at `offset`; false (and error() set) when any byte did not reach the
    // file.
    bool pwrite(const void* buf, std::size_t size, std::uint64_t offset);
    // fsync + close; returns the first error seen (0 = none).
    int closeFile();
    [[nodiscard]] int error() const noexcept { return mErr; }

private:
    int mFd = -1;
    int mErr = 0;
};

} // namespace sandref::detail

// An in-memory file for the harnesses whose reader only takes a path: the input bytes are
// written into a memfd and the reader opens it through /proc/self/fd/N, so fuzzing never
// writes to the disk and runs fast.
#pragma once

#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>

namespace sandref::fuzz {

class MemFile {
public:
    explicit MemFile(const char* name) : fd_(memfd_create(name, MFD_CLOEXEC)) {
        if (fd_ < 0) {
            die("memfd_create");
        }
        path_ = "/proc/self/fd/" + std::to_string(fd_);
    }
    ~MemFile() { close(fd_); }
    MemFile(const MemFile&) = delete;
    MemFile& operator=(const MemFile&) = delete;

    // Replaces the file's contents with `bytes` and returns the path that opens it.
    const std::string& write(std::string_view bytes) {
        if (ftruncate(fd_, 0) != 0) {
            die("ftruncate");
        }
        std::size_t done = 0;
        while (done < bytes.size()) {
            const ssize_t n =
                pwrite(fd_, bytes.data() + done, bytes.size() - done, static_cast<off_t>(done));
            if (n < 0 && errno == EINTR) {
                continue;
            }
            if (n <= 0) {
                die("pwrite");
            }
            done += static_cast<std::size_t>(n);
        }
        return path_;
    }

    [[nodiscard]] const std::string& path() const noexcept { return path_; }

private:
    // A harness that cannot set up its file would report every input as passing: stop instead.
    [[noreturn]] static void die(const char* what) {
        std::fprintf(stderr, "fuzz harness: %s failed: %s\n", what, std::strerror(errno));
        std::abort();
    }

    int fd_;
    std::string path_;
};

} // namespace sandref::fuzz

#include "sandref/core/files.h"

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <system_error>

#include <fcntl.h>
#include <unistd.h>

namespace sandref {

namespace {

namespace fs = std::filesystem;

std::string reason(int err) {
    return std::error_code(err, std::generic_category()).message();
}

} // namespace

std::string fileProblem(const std::string& path, bool regularOnly) {
    std::error_code ec;
    const fs::file_status st = fs::status(path, ec);
    if (ec) {
        return ec.message(); // ENOENT, ENOTDIR, ELOOP, ENAMETOOLONG, EACCES, ...
    }
    if (st.type() == fs::file_type::not_found) {
        return reason(ENOENT);
    }
    if (fs::is_directory(st)) {
        return "is a directory";
    }
    if (regularOnly && !fs::is_regular_file(st)) {
        return "not a regular file";
    }
    // Permission problems show only when opening (O_NONBLOCK: a pipe must not wait here).
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
    if (fd < 0) {
        return reason(errno);
    }
    ::close(fd);
    return "";
}

FileBytes readFileBounded(const std::string& path, std::size_t maxBytes, bool regularOnly) {
    FileBytes r;
    r.problem = fileProblem(path, regularOnly);
    if (!r.problem.empty()) {
        return r;
    }
    std::error_code ec;
    if (fs::is_regular_file(path, ec)) {
        r.size = fs::file_size(path, ec);
        if (ec) {
            r.problem = ec.message();
            return r;
        }
        if (r.size > maxBytes) {
            r.tooLarge = true;
            return r;
        }
    }
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        r.problem = reason(errno);
        return r;
    }
    constexpr std::size_t kChunk = std::size_t{1} << 16;
    while (r.bytes.size() <= maxBytes) {
        const std::size_t want = std::min(kChunk, maxBytes + 1 - r.bytes.size());
        const std::size_t old = r.bytes.size();
        r.bytes.resize(old + want);
        const ssize_t got = ::read(fd, r.bytes.data() + old, want);
        if (got < 0 && errno == EINTR) {
            r.bytes.resize(old);
            continue;
        }
        if (got < 0) {
            r.problem = reason(errno);
            break;
        }
        r.bytes.resize(old + static_cast<std::size_t>(got));
        if (got == 0) {
            break;
        }
    }
    ::close(fd);
    if (r.problem.empty() && r.bytes.size() > maxBytes) {
        r.tooLarge = true;
    }
    if (!r.problem.empty() || r.tooLarge) {
        r.bytes.clear();
    }
    if (r.size == 0) {
        r.size = r.bytes.size();
    }
    return r;
}

} // namespace sandref

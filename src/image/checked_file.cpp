#include "checked_file.h"

#include <cerrno>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace sandref::detail {

CheckedFile::CheckedFile(const std::string& path) {
    mFd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (mFd < 0) {
        mErr = errno;
    }
}

CheckedFile::~CheckedFile() {
    closeFile();
}

bool CheckedFile::pwrite(const void* buf, std::size_t size, std::uint64_t offset) {
    if (mErr != 0 || mFd < 0) {
        return false;
    }
    const char* p = static_cast<const char*>(buf);
    std::size_t done = 0;
    while (done < size) {
        const ssize_t n = ::pwrite(mFd, p + done, size - done,
                                   static_cast<off_t>(offset) + static_cast<off_t>(done));
        if (n < 0 && errno == EINTR) {
            continue;
        }
        if (n <= 0) {
            mErr = n < 0 ? errno : ENOSPC;
            return false;
        }
        done += static_cast<std::size_t>(n);
    }
    return true;
}

int CheckedFile::closeFile() {
    if (mFd >= 0) {
        if (mErr == 0 && ::fsync(mFd) != 0 && errno != EINVAL && errno != EROFS) {
            mErr = errno;
        }
        if (::close(mFd) != 0 && mErr == 0) {
            mErr = errno;
        }
        mFd = -1;
    }
    return mErr;
}

} // namespace sandref::detail

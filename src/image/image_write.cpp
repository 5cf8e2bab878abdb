#include "sandref/image/image_write.h"

#include <cerrno>
#include <cstring>
#include <system_error>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <OpenImageIO/filesystem.h>

#include "sandref/core/error.h"

namespace sandref {

namespace {

// An OpenImageIO output proxy over a file descriptor that checks every write.
class CheckedFileProxy final : public OIIO::Filesystem::IOProxy {
public:
    CheckedFileProxy(const std::string& path, int fd) : IOProxy(path, Write), mFd(fd) {}
    ~CheckedFileProxy() override { closeFile(); }
    CheckedFileProxy(const CheckedFileProxy&) = delete;
    CheckedFileProxy& operator=(const CheckedFileProxy&) = delete;

    const char* proxytype() const override { return "sandref-checked-file"; }
    void close() override {} // the file is closed by closeFile(), where the result is checked
    bool opened() const override { return mFd >= 0; }
    int64_t tell() override { return m_pos; }
    bool seek(int64_t offset) override {
        if (offset < 0) {
            return false;
        }
        m_pos = offset;
        return true;
    }
    size_t read(void*, size_t) override { return 0; }
    size_t pread(void*, size_t, int64_t) override { return 0; }
    size_t write(const void* buf, size_t size) override {
        const size_t n = pwrite(buf, size, m_pos);
        m_pos += static_cast<int64_t>(n);
        return n;
    }
    size_t pwrite(const void* buf, size_t size, int64_t offset) override {
        if (mErr != 0 || mFd < 0) {
            return 0;
        }
        const char* p = static_cast<const char*>(buf);
        size_t done = 0;
        while (done < size) {
            const ssize_t n = ::pwrite(mFd, p + done, size - done,
                                       static_cast<off_t>(offset) + static_cast<off_t>(done));
            if (n < 0 && errno == EINTR) {
                continue;
            }
            if (n <= 0) {
                mErr = n < 0 ? errno : ENOSPC;
                break;
            }
            done += static_cast<size_t>(n);
        }
        const int64_t end = offset + static_cast<int64_t>(done);
        if (end > mSize) {
            mSize = end;
        }
        return done;
    }
    size_t size() const override { return static_cast<size_t>(mSize); }
    void flush() const override {}

    // Flushes to the device and closes; returns the first error seen (0 = none).
    int closeFile() {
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
    [[nodiscard]] int firstError() const noexcept { return mErr; }

private:
    int mFd = -1;
    int mErr = 0;
    int64_t mSize = 0;
};

std::string oneLine(std::string s) {
    for (char& c : s) {
        if (c == '\n' || c == '\r') {
            c = ' ';
        }
    }
    while (!s.empty() && s.back() == ' ') {
        s.pop_back();
    }
    return s;
}

} // namespace

void writeImageChecked(const std::string& path, const std::string& display, const char* what,
                       const OIIO::ImageSpec& spec,
                       const std::function<bool(OIIO::ImageOutput& out)>& body) {
    const auto fail = [&](const std::string& why) {
        throw RenderError(display + ": cannot write " + what + ": " + why);
    };
    auto out = OIIO::ImageOutput::create(path);
    if (!out) {
        fail(oneLine(OIIO::geterror()));
    }
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) {
        fail(std::error_code(errno, std::generic_category()).message());
    }
    CheckedFileProxy proxy(path, fd);
    if (!out->set_ioproxy(&proxy)) {
        fail("the encoder cannot write through a checked file");
    }
    bool ok = out->open(path, spec);
    ok = ok && body(*out);
    ok = out->close() && ok;
    const std::string encoderMsg = oneLine(out->geterror());
    out.reset();
    const int err = proxy.closeFile();
    // The system's reason first: a full disk also makes the encoder fail, with a vaguer message.
    if (err != 0) {
        fail(std::error_code(err, std::generic_category()).message());
    }
    if (!ok) {
        fail(encoderMsg.empty() ? std::string("the encoder failed") : encoderMsg);
    }
}

} // namespace sandref

#include "sandref/core/output_files.h"

#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <system_error>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "sandref/core/error.h"

namespace sandref {

namespace {

namespace fs = std::filesystem;

std::string reason(int err) {
    return std::error_code(err, std::generic_category()).message();
}

// Temporaries that a signal handler must remove. A handler may only use async-signal-safe
// calls, so the names live in fixed arrays and slots are claimed with atomics.
constexpr int kSlots = 256;
constexpr std::size_t kPathMax = 4096;
struct CleanupRegistry {
    std::array<std::array<char, kPathMax>, kSlots> path{};
    std::array<std::atomic<bool>, kSlots> live{};
};
CleanupRegistry& registry() {
    static CleanupRegistry r;
    return r;
}

int claimSlot(const std::string& p) {
    if (p.size() >= kPathMax) {
        return -1;
    }
    CleanupRegistry& r = registry();
    static std::mutex m;
    const std::lock_guard lock(m);
    for (int i = 0; i < kSlots; ++i) {
        auto& live = r.live[static_cast<std::size_t>(i)];
        if (!live.load()) {
            auto& buf = r.path[static_cast<std::size_t>(i)];
            std::memcpy(buf.data(), p.c_str(), p.size() + 1);
            live.store(true);
            return i;
        }
    }
    return -1;
}

void releaseSlot(int slot) noexcept {
    if (slot >= 0) {
        registry().live[static_cast<std::size_t>(slot)].store(false);
    }
}

extern "C" void removeTemporariesAndDie(int sig) {
    CleanupRegistry& r = registry();
    for (int i = 0; i < kSlots; ++i) {
        if (r.live[static_cast<std::size_t>(i)].load()) {
            ::unlink(r.path[static_cast<std::size_t>(i)].data());
        }
    }
    // Die of the same signal, so the caller sees the usual status (130 for SIGINT in a shell).
    std::signal(sig, SIG_DFL);
    std::raise(sig);
}

void installSignalCleanup() {
    static std::once_flag once;
    std::call_once(once, [] {
        for (const int sig : {SIGINT, SIGTERM, SIGHUP}) {
            struct sigaction old {};
            if (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) {
                continue; // nohup and friends: keep ignoring
            }
            struct sigaction sa {};
            sa.sa_handler = removeTemporariesAndDie;
            sigemptyset(&sa.sa_mask);
            ::sigaction(sig, &sa, nullptr);
        }
        ignoreFileSizeSignal();
    });
}

// The folder of `path` ("." for a bare name).
fs::path folderOf(const std::string& path) {
    const fs::path dir = fs::path(path).parent_path();
    return dir.empty() ? fs::path(".") : dir;
}

// ".<stem>.<tag><pid>-<n><ext>" in the folder of `target`, created exclusively. With `slot`,
// each name is claimed for the signal handler before the file is created (and released when
// the name is taken), so there is no moment in which the file exists but a signal would leave
// it behind.
std::string createUnique(const std::string& target, const char* tag, int& fdOut,
                         int* slot = nullptr) {
    const fs::path t(target);
    const fs::path dir = folderOf(target);
    int lastErr = 0;
    for (int n = 0; n < 1000; ++n) {
        const fs::path name =
            dir / ("." + t.stem().string() + "." + tag + std::to_string(::getpid()) + "-" +
                   std::to_string(n) + t.extension().string());
        if (slot != nullptr) {
            *slot = claimSlot(name.string());
        }
        const int fd = ::open(name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
        if (fd >= 0) {
            fdOut = fd;
            return name.string();
        }
        lastErr = errno;
        if (slot != nullptr) {
            releaseSlot(*slot);
            *slot = -1;
        }
        if (lastErr != EEXIST) {
            break;
        }
    }
    throw RenderError(target + ": cannot create a temporary file in '" + dir.string() +
                      "': " + reason(lastErr));
}

} // namespace

void ignoreFileSizeSignal() noexcept {
    std::signal(SIGXFSZ, SIG_IGN);
}

void checkOutputPath(const std::string& path) {
    if (path.empty()) {
        throw InputError("output file name is empty");
    }
    const fs::path dir = folderOf(path);
    std::error_code ec;
    const fs::file_status ds = fs::status(dir, ec);
    if (ec || !fs::is_directory(ds)) {
        throw InputError(
            path + ": output folder '" + dir.string() + "' does not exist" +
            (ec && ec != std::errc::no_such_file_or_directory ? " (" + ec.message() + ")" : ""));
    }
    const fs::file_status ts = fs::status(path, ec);
    if (!ec && fs::is_directory(ts)) {
        throw InputError(path + ": is a folder");
    }
}

bool sameOutputFile(const std::string& a, const std::string& b) {
    std::error_code ec1, ec2;
    if (fs::equivalent(a, b, ec1)) {
        return true;
    }
    const fs::path pa = fs::weakly_canonical(fs::absolute(a, ec1), ec1);
    const fs::path pb = fs::weakly_canonical(fs::absolute(b, ec2), ec2);
    return !ec1 && !ec2 && pa == pb;
}

void writeFileChecked(const std::string& path, std::string_view bytes, std::string_view what,
                      bool sync) {
    const auto fail = [&](int err) {
        throw RenderError(path + ": cannot write " + std::string(what) + ": " + reason(err));
    };
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) {
        fail(errno);
    }
    std::size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0 && errno == EINTR) {
            continue;
        }
        if (n <= 0) {
            const int err = n < 0 ? errno : ENOSPC;
            ::close(fd);
            fail(err);
        }
        done += static_cast<std::size_t>(n);
    }
    if (sync && ::fsync(fd) != 0 && errno != EINVAL && errno != EROFS) {
        const int err = errno;
        ::close(fd);
        fail(err);
    }
    if (::close(fd) != 0) {
        fail(errno);
    }
}

OutputSet::OutputSet() {
    installSignalCleanup();
}

OutputSet::~OutputSet() {
    abandon();
}

std::string OutputSet::add(const std::string& path) {
    checkOutputPath(path);
    for (const Entry& e : mEntries) {
        if (sameOutputFile(e.target, path)) {
            throw InputError(path + ": names the same file as the output '" + e.target + "'");
        }
    }
    int fd = -1;
    Entry e;
    e.target = path;
    e.temp = createUnique(path, "tmp", fd, &e.slot);
    ::close(fd);
    mEntries.push_back(e);
    return e.temp;
}

void OutputSet::commit() {
    struct Backup {
        std::string path; // hard link to the old target, or empty when there was none
        bool replaced = false;
    };
    std::vector<Backup> backups(mEntries.size());
    const auto cleanBackups = [&] {
        for (const Backup& b : backups) {
            if (!b.path.empty()) {
                ::unlink(b.path.c_str());
            }
        }
    };
    const auto rollBack = [&](const std::string& why) {
        for (std::size_t i = 0; i < mEntries.size(); ++i) {
            if (backups[i].replaced) {
                if (!backups[i].path.empty()) {
                    ::rename(backups[i].path.c_str(), mEntries[i].target.c_str());
                    backups[i].path.clear();
                } else {
                    ::unlink(mEntries[i].target.c_str());
                }
            }
        }
        cleanBackups();
        abandon();
        throw RenderError(why);
    };
    // Keep every old target reachable under a second name until all renames have succeeded.
    for (std::size_t i = 0; i < mEntries.size(); ++i) {
        struct stat st {};
        if (::lstat(mEntries[i].target.c_str(), &st) != 0) {
            continue; // nothing to keep
        }
        int fd = -1;
        std::string name;
        try {
            name = createUnique(mEntries[i].target, "old", fd);
        } catch (const RenderError& e) {
            rollBack(e.what());
        }
        ::close(fd);
        ::unlink(name.c_str());
        if (::link(mEntries[i].target.c_str(), name.c_str()) != 0) {
            rollBack(mEntries[i].target +
                     ": cannot keep the old file while replacing it: " + reason(errno));
        }
        backups[i].path = name;
    }
    for (std::size_t i = 0; i < mEntries.size(); ++i) {
        if (::rename(mEntries[i].temp.c_str(), mEntries[i].target.c_str()) != 0) {
            rollBack(mEntries[i].target + ": cannot write output file: " + reason(errno));
        }
        backups[i].replaced = true;
        releaseSlot(mEntries[i].slot);
        mEntries[i].slot = -1;
    }
    cleanBackups();
    mEntries.clear();
}

void OutputSet::abandon() noexcept {
    // A temporary already renamed over its target no longer exists under its name.
    for (Entry& e : mEntries) {
        ::unlink(e.temp.c_str());
        releaseSlot(e.slot);
        e.slot = -1;
    }
    mEntries.clear();
}

} // namespace sandref

// The suite's small tools (suite.h): the pixel hash, the machine a result came from, the sweep of
// dead writers' temporaries, atomic single files, and child processes with a time limit.
#include <algorithm>
#include <bit>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>
#include <string_view>
#include <thread>

#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <xxhash.h>

#include "sandref/core/error.h"
#include "sandref/core/output_files.h"
#include "sandref/core/simd.h"
#include "sandref/image/image.h"
#include "suite.h"
#include "suite_internal.h"

extern char** environ;

namespace sandref::cli::suite {

namespace fs = std::filesystem;

namespace {

// XXH3's 128-bit streaming state, freed on every path.
class Xxh128 {
public:
    Xxh128() : mState(XXH3_createState()) {
        if (mState == nullptr || XXH3_128bits_reset(mState) != XXH_OK) {
            XXH3_freeState(mState);
            throw RenderError("pixel hash: xxHash failed to start a digest");
        }
    }
    ~Xxh128() { XXH3_freeState(mState); }
    Xxh128(const Xxh128&) = delete;
    Xxh128& operator=(const Xxh128&) = delete;
    void add(const void* p, std::size_t n) {
        if (XXH3_128bits_update(mState, p, n) != XXH_OK) {
            throw RenderError("pixel hash: xxHash failed");
        }
    }
    void add(const std::string& s) { add(s.data(), s.size()); }
    // The canonical (big-endian) form of the digest, as 32 lower-case hex digits.
    std::string hex() const {
        XXH128_canonical_t c;
        XXH128_canonicalFromHash(&c, XXH3_128bits_digest(mState));
        static const char* kHex = "0123456789abcdef";
        std::string s;
        for (unsigned char b : c.digest) {
            s += kHex[b >> 4];
            s += kHex[b & 15];
        }
        return s;
    }

private:
    XXH3_state_t* mState;
};

} // namespace

std::string pixelHash(const std::string& exr) {
    return pixelHash(readImage(exr));
}

std::string pixelHash(const Image& img) {
    // Where each hashed value of a pixel sits in the pixel, in name order.
    std::vector<std::uint32_t> order(img.channels.size());
    std::iota(order.begin(), order.end(), std::uint32_t{0});
    std::sort(order.begin(), order.end(),
              [&](std::uint32_t a, std::uint32_t b) { return img.channels[a] < img.channels[b]; });
    Xxh128 h;
    h.add("sandref-pixels 2\n" + std::to_string(img.width) + "x" + std::to_string(img.height) +
          " " + std::to_string(img.channels.size()) + "\n");
    for (std::size_t c : order) {
        h.add(img.channels[c] + "\n");
    }
    // Row by row, each pixel's values in name order, as 32-bit little-endian floats: one pass
    // over the interleaved array (a pass per channel would read all of it once per channel).
    const std::size_t nc = img.channels.size(), w = static_cast<std::size_t>(img.width);
    const bool identity = std::is_sorted(order.begin(), order.end());
    std::vector<std::uint32_t> row(w * nc);
    for (std::size_t y = 0; y < static_cast<std::size_t>(img.height); ++y) {
        const float* src = img.values.data() + y * w * nc;
        if (identity && std::endian::native == std::endian::little) {
            h.add(src, row.size() * sizeof(float)); // already the hashed bytes
            continue;
        }
        if (identity) {
            std::memcpy(row.data(), src, row.size() * sizeof(float));
        } else {
            // Both rows walked by pointer: a load of the offset, a load of the value and a
            // store each (about 40 % faster than indexing both from the row's start,
            // docs/suites.md, "Cost of the suite").
            std::uint32_t* out = row.data();
            const std::uint32_t* from = order.data();
            for (std::size_t x = 0; x < w; ++x, src += nc, out += nc) {
                for (std::size_t k = 0; k < nc; ++k) {
                    out[k] = std::bit_cast<std::uint32_t>(src[from[k]]);
                }
            }
        }
        if constexpr (std::endian::native == std::endian::big) {
            for (std::uint32_t& b : row) {
                b = __builtin_bswap32(b);
            }
        }
        h.add(row.data(), row.size() * sizeof(std::uint32_t));
    }
    return h.hex();
}

Machine thisMachine() {
    // Read once a process: every marker and reference record names it.
    static const Machine machine = [] {
        Machine m;
        char host[256] = {};
        if (::gethostname(host, sizeof host - 1) == 0) {
            m.host = host;
        }
        std::ifstream cpu("/proc/cpuinfo");
        std::string line;
        while (std::getline(cpu, line)) {
            if (line.rfind("model name", 0) == 0 && line.find(':') != std::string::npos) {
                m.cpu = line.substr(line.find(':') + 2);
                break;
            }
        }
        m.simd = activeSimdTarget();
        return m;
    }();
    return machine;
}

namespace {

// The PID in OutputSet's temporary names, ".<stem>.tmp<PID>-<n><ext>" (and ".bak<PID>-<n><ext>"
// for the links of a commit), or 0 for any other name.
long temporaryPid(const std::string& name) {
    if (name.size() < 2 || name[0] != '.') {
        return 0;
    }
    const auto isDigit = [](char c) { return c >= '0' && c <= '9'; };
    for (std::size_t p = name.find('.', 1); p != std::string::npos; p = name.find('.', p + 1)) {
        const std::string_view rest = std::string_view(name).substr(p + 1);
        if (!rest.starts_with("tmp") && !rest.starts_with("bak")) {
            continue;
        }
        std::size_t i = 3;
        while (i < rest.size() && isDigit(rest[i])) {
            ++i;
        }
        const std::size_t pidDigits = i - 3;
        if (pidDigits == 0 || pidDigits > 9 || i >= rest.size() || rest[i] != '-') {
            continue;
        }
        const std::size_t n0 = ++i;
        while (i < rest.size() && isDigit(rest[i])) {
            ++i;
        }
        // Then the end of the name, or one extension without a further dot.
        if (i > n0 && (i == rest.size() ||
                       (rest[i] == '.' && rest.find('.', i + 1) == std::string_view::npos))) {
            return std::stol(std::string(rest.substr(3, pidDigits)));
        }
    }
    return 0;
}

} // namespace

std::size_t sweepTemporaries(const std::string& dir) {
    std::size_t removed = 0;
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) {
        return 0;
    }
    for (auto it = fs::recursive_directory_iterator(dir, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
        const long pid = temporaryPid(it->path().filename().string());
        if (pid == 0 || !it->is_regular_file(ec)) {
            continue;
        }
        if (pid > 0 && pid != ::getpid() && ::kill(static_cast<pid_t>(pid), 0) != 0 &&
            errno == ESRCH && fs::remove(it->path(), ec)) {
            ++removed;
        }
    }
    return removed;
}

void writeAtomically(const std::string& path, const std::string& bytes, const char* what,
                     bool sync) {
    OutputSet set;
    writeFileChecked(set.add(path), bytes, what, sync);
    set.commit();
}

std::string readText(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) {
        throw InputError(path + ": cannot read: " + std::strerror(errno));
    }
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

std::string fileNameOf(const std::string& id) {
    std::string s = id;
    for (char& c : s) {
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '-' && c != '_') {
            c = '_';
        }
    }
    return s.empty() || s[0] == '.' ? "_" + s : s;
}

std::string shellQuote(const std::string& s) {
    std::string q = "'";
    for (char c : s) {
        q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    }
    return q + "'";
}

std::vector<std::string> splitCommand(const std::string& text) {
    std::vector<std::string> words;
    std::string w;
    bool inWord = false;
    char quote = 0;
    for (char c : text) {
        if (quote != 0) {
            if (c == quote) {
                quote = 0;
            } else {
                w += c;
            }
        } else if (c == '\'' || c == '"') {
            quote = c;
            inWord = true;
        } else if (c == ' ' || c == '\t' || c == '\n') {
            if (inWord) {
                words.push_back(w);
                w.clear();
                inWord = false;
            }
        } else {
            w += c;
            inWord = true;
        }
    }
    if (quote != 0) {
        throw InputError(std::string("unterminated ") + quote + " quote");
    }
    if (inWord) {
        words.push_back(w);
    }
    if (words.empty()) {
        throw InputError("an empty command");
    }
    return words;
}

ChildResult runChild(const std::vector<std::string>& argv, double timeout) {
    ChildResult r;
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) {
        r.error = std::string("cannot make a pipe: ") + std::strerror(errno);
        return r;
    }
    posix_spawn_file_actions_t fa;
    posix_spawnattr_t attr;
    posix_spawn_file_actions_init(&fa);
    posix_spawnattr_init(&attr);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_adddup2(&fa, fds[1], 2);
    // Its own process group, so a timeout kills what it started too; default signals.
    sigset_t none, all;
    sigemptyset(&none);
    sigfillset(&all);
    posix_spawnattr_setsigmask(&attr, &none);
    posix_spawnattr_setsigdefault(&attr, &all);
    posix_spawnattr_setpgroup(&attr, 0);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK |
                                        POSIX_SPAWN_SETSIGDEF);
    std::vector<char*> args;
    for (const std::string& a : argv) {
        args.push_back(const_cast<char*>(a.c_str()));
    }
    args.push_back(nullptr);
    pid_t pid = -1;
    const int rc = ::posix_spawnp(&pid, args[0], &fa, &attr, args.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    posix_spawnattr_destroy(&attr);
    ::close(fds[1]);
    if (rc != 0) {
        ::close(fds[0]);
        r.error = "cannot run '" + argv[0] + "': " + std::strerror(rc);
        return r;
    }
    constexpr std::size_t kKeep = 64 * 1024;
    std::string err;
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::milliseconds(static_cast<long long>(timeout * 1000.0));
    for (;;) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                              deadline - std::chrono::steady_clock::now())
                              .count();
        if (left <= 0) {
            r.timedOut = true;
            ::kill(-pid, SIGKILL);
            break;
        }
        pollfd p{fds[0], POLLIN, 0};
        const int n = ::poll(&p, 1, static_cast<int>(std::min<long long>(left, 1000)));
        if (n < 0 && errno != EINTR) {
            break;
        }
        if (n > 0) {
            char buf[4096];
            const ssize_t got = ::read(fds[0], buf, sizeof buf);
            if (got <= 0) {
                break; // every writer closed: the child (and what it started) is done with it
            }
            err.append(buf, static_cast<std::size_t>(got));
            if (err.size() > 2 * kKeep) {
                err.erase(0, err.size() - kKeep);
            }
        }
    }
    ::close(fds[0]);
    // A child that closed its standard error early still has its deadline.
    int status = 0;
    for (;;) {
        const pid_t w = ::waitpid(pid, &status, r.timedOut ? 0 : WNOHANG);
        if (w == pid || (w < 0 && errno != EINTR)) {
            break;
        }
        if (w == 0 && std::chrono::steady_clock::now() >= deadline) {
            r.timedOut = true;
            ::kill(-pid, SIGKILL);
        } else if (w == 0) {
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
    }
    if (WIFEXITED(status)) {
        r.status = WEXITSTATUS(status);
    } else if (WIFSIGNALED(status)) {
        r.signal = WTERMSIG(status);
    }
    // The last 20 lines, at most 2000 bytes.
    while (!err.empty() && (err.back() == '\n' || err.back() == '\r')) {
        err.pop_back();
    }
    std::size_t cut = err.size() > 2000 ? err.size() - 2000 : 0;
    std::size_t at = err.size();
    for (int lines = 0; lines < 20 && at > cut; ++lines) {
        const std::size_t nl = err.rfind('\n', at - 1);
        if (nl == std::string::npos || nl < cut) {
            break;
        }
        at = nl;
        if (lines == 19) {
            cut = nl + 1;
        }
    }
    r.stderrTail = err.substr(cut);
    return r;
}

} // namespace sandref::cli::suite

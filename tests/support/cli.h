// Running the `sandref` tool from a test: exit status, stdout and stderr of one command line.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

namespace sandref::test {

struct Run {
    int status = -1; // exit status, or -1 when killed by a signal
    int signal = 0;  // the signal that ended it, if any
    std::string out, err;
};

inline std::string slurp(const std::filesystem::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

// An empty folder of the test's own under the system's temporary folder.
// The process id keeps two test runs on one machine (two build trees) out of each other's way.
inline std::filesystem::path tempDir(const std::string& name) {
    const std::filesystem::path d = std::filesystem::temp_directory_path() /
                                    ("sandref-test-" + name + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    return d;
}

// Runs `<prefix> sandref <args>` through the shell, with no standard input; `prefix` may set
// limits first (e.g. "ulimit -f 16;"). Output is captured in files inside `dir`.
inline Run run(const std::string& args, const std::filesystem::path& dir,
               const std::string& prefix = "") {
    const std::filesystem::path out = dir / "stdout.txt", err = dir / "stderr.txt";
    const std::string cmd = prefix + " " + std::string(SANDREF_CLI) + " " + args + " >" +
                            out.string() + " 2>" + err.string() + " </dev/null";
    const std::string shell = "/bin/sh -c '" + cmd + "'";
    const int raw = std::system(shell.c_str());
    Run r;
    if (WIFEXITED(raw)) {
        r.status = WEXITSTATUS(raw);
        // sh reports a child killed by signal N as exit status 128 + N
        if (r.status > 128 && r.status < 128 + 65) {
            r.signal = r.status - 128;
        }
    }
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
}

inline std::size_t lines(const std::string& s) {
    std::size_t n = 0;
    for (char c : s) {
        n += c == '\n' ? 1u : 0u;
    }
    return n;
}

// Names in `dir` other than the captured stdout/stderr files, sorted.
inline std::vector<std::string> listFolder(const std::filesystem::path& dir) {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
        const std::string n = e.path().filename().string();
        if (n != "stdout.txt" && n != "stderr.txt") {
            names.push_back(n);
        }
    }
    std::sort(names.begin(), names.end());
    return names;
}

inline const std::string kSource = SANDREF_SOURCE_DIR;

} // namespace sandref::test

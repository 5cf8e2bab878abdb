// Output safety end to end (docs/reliability.md): outputs are checked before rendering, written
// all or nothing, never two names for one file, no temporaries left behind by a failure or a
// signal, and frames too large for the memory limit are refused before anything is allocated.
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include <catch2/catch.hpp>
#include <sys/types.h>
#include <unistd.h>

#include "support/cli.h"

namespace fs = std::filesystem;
using namespace sandref::test;

namespace {

const std::string kDunes = kSource + "/scenes/dunes.json";
const std::string kSmall = " --width 64 --height 36 ";

void writeText(const fs::path& p, const std::string& text) {
    std::ofstream(p, std::ios::binary) << text;
}

} // namespace

TEST_CASE("cli outputs: a PNG as the layered output is refused before rendering",
          "[cli][outputs]") {
    const fs::path d = tempDir("out-ext");
    const Run r = run("render " + kDunes + kSmall + "-o " + (d / "x.png").string(), d);
    CHECK(r.status == 2);
    CHECK(r.err == "sandref: error: " + (d / "x.png").string() +
                       ": the layered output (-o) must be a .exr file\n");
    const Run p = run("render " + kDunes + kSmall + "-o " + (d / "x.exr").string() + " --png " +
                          (d / "x.tif").string(),
                      d);
    CHECK(p.status == 2);
    CHECK(p.err == "sandref: error: " + (d / "x.tif").string() +
                       ": the preview image (--png) must be a .png file\n");
    CHECK(listFolder(d).empty());
}

TEST_CASE("cli outputs: two names for one file are a usage error", "[cli][outputs]") {
    const fs::path d = tempDir("out-same");
    writeText(d / "a.exr", "old exr");
    fs::create_symlink(d / "a.exr", d / "a.png");
    const Run r = run("render " + kDunes + kSmall + "-o " + (d / "a.exr").string() + " --png " +
                          (d / "a.png").string(),
                      d);
    CHECK(r.status == 2);
    CHECK(r.err == "sandref: error: " + (d / "a.png").string() +
                       ": names the same file as the output '" + (d / "a.exr").string() + "'\n");
    CHECK(slurp(d / "a.exr") == "old exr");
    CHECK(listFolder(d) == std::vector<std::string>{"a.exr", "a.png"});
}

TEST_CASE("cli outputs: shorthand options are validated like the values they override",
          "[cli][outputs]") {
    const fs::path d = tempDir("out-shorthand");
    const std::string o = " -o " + (d / "x.exr").string();
    struct Case {
        std::string args, message;
    };
    const Case cases[] = {
        {"--width -1", "--width: must be in [1, 16384] (got -1)"},
        {"--width 0", "--width: must be in [1, 16384] (got 0)"},
        {"--height -5", "--height: must be in [1, 16384] (got -5)"},
        {"--tile 0", "--tile: must be in [8, 256] (got 0)"},
        {"--tile -8", "--tile: must be in [8, 256] (got -8)"},
        {"--width 99999999999999999999", "--width: must be in [1, 16384] (got 1e+20)"},
        {"--width 2.5", "--width: expected an integer, got 2.5"},
        {"--height abc", "--height: expected an integer, got string"},
        {"--tile 1e400", "--tile: number out of range: 1e400"},
    };
    for (const Case& c : cases) {
        INFO(c.args);
        const Run r = run("render " + kDunes + " " + c.args + o, d);
        CHECK(r.status == 2);
        CHECK(r.err == "sandref: error: " + c.message + "\n");
    }
    CHECK(listFolder(d).empty());
}

TEST_CASE("cli outputs: a PNG path that is a folder leaves the old EXR as it was",
          "[cli][outputs]") {
    const fs::path d = tempDir("out-folder");
    writeText(d / "a.exr", "old exr");
    fs::create_directory(d / "a.png");
    const Run r = run("render " + kDunes + kSmall + "-o " + (d / "a.exr").string(), d);
    CHECK(r.status == 2);
    CHECK(r.err == "sandref: error: " + (d / "a.png").string() + ": is a folder\n");
    CHECK(slurp(d / "a.exr") == "old exr");
    CHECK(listFolder(d) == std::vector<std::string>{"a.exr", "a.png"});
}

TEST_CASE("cli outputs: a write that fails for lack of room replaces nothing", "[cli][outputs]") {
    // RLIMIT_FSIZE (ulimit -f, in KiB) makes every write past 16 KiB fail with EFBIG, as a full
    // disk would with ENOSPC: the EXR of every channel does not fit, the PNG would.
    const fs::path d = tempDir("out-full");
    writeText(d / "a.exr", "old exr");
    writeText(d / "a.png", "old png");
    const Run r =
        run("render " + kDunes + kSmall + "-o " + (d / "a.exr").string(), d, "ulimit -f 16;");
    CHECK(r.status == 1);
    CHECK(r.err ==
          "sandref: error: " + (d / "a.exr").string() + ": cannot write EXR: File too large\n");
    CHECK(slurp(d / "a.exr") == "old exr");
    CHECK(slurp(d / "a.png") == "old png");
    CHECK(listFolder(d) == std::vector<std::string>{"a.exr", "a.png"});
    // With room, both are replaced together.
    const Run ok = run("render " + kDunes + kSmall + "-q -o " + (d / "a.exr").string(), d);
    CHECK(ok.status == 0);
    CHECK(slurp(d / "a.exr").substr(0, 4) == "\x76\x2f\x31\x01");
    CHECK(slurp(d / "a.png").substr(1, 3) == "PNG");
    CHECK(listFolder(d) == std::vector<std::string>{"a.exr", "a.png"});
}

TEST_CASE("cli outputs: SIGTERM while running leaves no temporary file", "[cli][outputs]") {
    const fs::path d = tempDir("out-signal");
    writeText(d / "a.exr", "old exr");
    const std::string cmd = std::string(SANDREF_CLI) + " render " + kDunes +
                            " --width 1280 --height 720 -q -o " + (d / "a.exr").string();
    const pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
        ::execl("/bin/sh", "sh", "-c", ("exec " + cmd + " 2>/dev/null").c_str(),
                static_cast<char*>(nullptr));
        ::_exit(127);
    }
    // The temporaries exist from before the render starts until the outputs are renamed.
    bool sawTemporary = false;
    for (int i = 0; i < 6000 && !sawTemporary; ++i) {
        for (const std::string& n : listFolder(d)) {
            sawTemporary |= n.rfind(".a.tmp", 0) == 0;
        }
        if (!sawTemporary) {
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
    }
    REQUIRE(sawTemporary);
    ::kill(pid, SIGTERM);
    int status = 0;
    REQUIRE(::waitpid(pid, &status, 0) == pid);
    CHECK(WIFSIGNALED(status));
    CHECK(WTERMSIG(status) == SIGTERM);
    CHECK(slurp(d / "a.exr") == "old exr");
    CHECK(listFolder(d) == std::vector<std::string>{"a.exr"});
}

TEST_CASE("cli outputs: textures are exported all or nothing", "[cli][outputs][textures]") {
    const fs::path d = tempDir("out-textures");
    const fs::path dir = d / "tex";
    fs::create_directories(dir / "manifest.json"); // the manifest cannot be written
    const Run r = run("textures " + kDunes + " --out " + dir.string(), d);
    CHECK(r.status == 2);
    CHECK(r.err == "sandref: error: " + (dir / "manifest.json").string() + ": is a folder\n");
    CHECK(listFolder(dir) == std::vector<std::string>{"manifest.json"});
}

TEST_CASE("cli outputs: a frame beyond the memory limit is refused before allocating",
          "[cli][outputs][memory]") {
    const fs::path d = tempDir("out-memory");
    const Run r = run("render " + kDunes + " --width 16384 --height 16384 --max-memory 8G -o " +
                          (d / "a.exr").string(),
                      d);
    CHECK(r.status == 2);
    CHECK(lines(r.err) == 1);
    CHECK(r.err.rfind("sandref: error: " + kDunes + ": the render needs about ", 0) == 0);
    CHECK(r.err.find("more than the memory limit 8.0 GiB (--max-memory 8G)") != std::string::npos);
    const Run bad =
        run("render " + kDunes + " --max-memory 12parsecs -o " + (d / "a.exr").string(), d);
    CHECK(bad.status == 2);
    CHECK(bad.err == "sandref: error: --max-memory: expected a size like 512M, 8G or a number of "
                     "bytes (got '12parsecs')\n");
    CHECK(listFolder(d).empty());
}

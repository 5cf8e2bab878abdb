// Replays files through a fuzz target's LLVMFuzzerTestOneInput without libFuzzer, so the
// ordinary (g++) builds run every committed corpus and regression input under ctest.
//
//   fuzz_replay_<target> FOLDER...
//
// Every regular file in each folder (not recursing, hidden files skipped) is one input, read
// in name order. A crash or an escaping exception ends the run with its input named on
// stderr; a missing folder, or no input at all, is an error too, so a mistyped path cannot
// turn the test into one that always passes.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

namespace fs = std::filesystem;

std::vector<fs::path> inputsIn(const fs::path& dir) {
    std::vector<fs::path> files;
    std::error_code ec;
    for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
        const std::string name = e.path().filename().string();
        if (e.is_regular_file() && !name.empty() && name[0] != '.') {
            files.push_back(e.path());
        }
    }
    if (ec) {
        throw std::runtime_error("cannot list folder '" + dir.string() + "': " + ec.message());
    }
    std::sort(files.begin(), files.end());
    return files;
}

std::string readAll(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    if (!in) {
        throw std::runtime_error("cannot read '" + p.string() + "'");
    }
    std::ostringstream bytes;
    bytes << in.rdbuf();
    return bytes.str();
}

} // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: %s FOLDER...\n", argv[0]);
        return 2;
    }
    std::vector<fs::path> inputs;
    try {
        for (int i = 1; i < argc; ++i) {
            const std::vector<fs::path> files = inputsIn(argv[i]);
            inputs.insert(inputs.end(), files.begin(), files.end());
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "replay: %s\n", e.what());
        return 2;
    }
    if (inputs.empty()) {
        std::fprintf(stderr, "replay: no input files in the given folders\n");
        return 1;
    }
    for (const fs::path& p : inputs) {
        const std::string bytes = readAll(p);
        // Named before running, so a crash that takes the process down still says which input.
        std::fprintf(stderr, "replay: %s\n", p.string().c_str());
        // An exception escaping here is a finding: it reaches std::terminate and fails the test.
        LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    }
    std::printf("replayed %zu inputs\n", inputs.size());
    return 0;
}

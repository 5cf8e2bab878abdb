// `sandref params`: the scene parameter table on the command line.
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "sandref/scene/params.h"
#include "support/cli.h"

namespace fs = std::filesystem;
using namespace sandref::test;

namespace {

// The columns of one line of `sandref params`: separated by two or more spaces.
std::vector<std::string> columns(const std::string& line) {
    std::vector<std::string> cols;
    std::size_t i = 0;
    while (i < line.size()) {
        std::size_t gap = line.find("  ", i);
        if (gap == std::string::npos) {
            gap = line.size();
        }
        cols.push_back(line.substr(i, gap - i));
        i = line.find_first_not_of(' ', gap);
        if (i == std::string::npos) {
            break;
        }
    }
    return cols;
}

} // namespace

TEST_CASE("cli: params lists every parameter with its path, type, default and range", "[cli]") {
    const fs::path d = tempDir("params");
    const Run r = run("params", d);
    CHECK(r.status == 0);
    CHECK(r.err.empty());
    std::size_t params = 0;
    std::istringstream in(r.out);
    std::string line;
    std::vector<std::string> glint, point;
    bool inPoint = false;
    while (std::getline(in, line)) {
        if (line.rfind("# ", 0) == 0) {
            inPoint = line.rfind("# point light", 0) == 0;
            continue;
        }
        if (line.empty()) {
            continue;
        }
        ++params;
        const std::vector<std::string> c = columns(line);
        if (c[0] == "materials.<name>.glint.exponent") {
            glint = c;
        }
        if (inPoint && c[0] == "lights[i].intensity") {
            point = c;
        }
    }
    std::size_t expected = 0;
    for (const sandref::SceneParamGroup& g : sandref::sceneParams()) {
        expected += g.params.size();
    }
    CHECK(params == expected);
    CHECK(glint == std::vector<std::string>{"materials.<name>.glint.exponent", "number", "512",
                                            "[0, 16384]", "e, the lobe's exponent"});
    CHECK(point == std::vector<std::string>{"lights[i].intensity", "number", "1", "[0, 1000000]",
                                            "radiant intensity in W/sr"});
}

TEST_CASE("cli: params --markdown prints the tables of docs/scene-format.md", "[cli]") {
    const fs::path d = tempDir("params-md");
    const Run r = run("params --markdown", d);
    CHECK(r.status == 0);
    std::string expected;
    for (const sandref::SceneParamTable& t : sandref::sceneParamTables()) {
        expected += "<!-- params:begin " + t.name + " -->\n" + t.markdown + "<!-- params:end -->\n";
    }
    CHECK(r.out == expected);
}

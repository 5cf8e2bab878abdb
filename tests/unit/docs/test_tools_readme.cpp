// tools/README.md lists every file in tools/, one line each ("- `name`: what it does and how to
// run it"), and names nothing that is not there.
#include <catch2/catch.hpp>

#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "doc_files.h"

namespace fs = std::filesystem;
using sandref::test::kRoot;
using sandref::test::readText;

namespace {

// The entries of a tools list: name -> the number of lines that list it, each line's text after
// the name in `rest` (for the last such line).
struct ToolEntries {
    std::map<std::string, int> count;
    std::map<std::string, std::string> rest;
};

ToolEntries toolEntries(const std::string& text) {
    ToolEntries e;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
        if (line.rfind("- `", 0) != 0) {
            continue;
        }
        const std::size_t end = line.find('`', 3);
        if (end == std::string::npos) {
            continue;
        }
        const std::string name = line.substr(3, end - 3);
        ++e.count[name];
        e.rest[name] = line.substr(end + 1);
    }
    return e;
}

} // namespace

TEST_CASE("tools/README.md: the entries of a list are read", "[docs]") {
    const ToolEntries e = toolEntries(
        "# tools\n\n- `bench`: times a frame: `tools/bench`.\n- `x.cpp`: y\n"
        "  - `nested`: not an entry\ntext - `inline`: not one either\n- `bench`: again\n");
    CHECK(e.count == std::map<std::string, int>{{"bench", 2}, {"x.cpp", 1}});
    CHECK(e.rest.at("x.cpp") == ": y");
}

TEST_CASE("tools/README.md lists every file in tools/ once, and only those", "[docs]") {
    const fs::path dir = kRoot / "tools";
    const ToolEntries e = toolEntries(readText(dir / "README.md"));
    std::set<std::string> files;
    for (const auto& f : fs::directory_iterator(dir)) {
        if (f.is_regular_file() && f.path().filename() != "README.md") {
            files.insert(f.path().filename().string());
        }
    }
    REQUIRE(files.size() > 20);
    for (const std::string& f : files) {
        INFO("tools/" << f << " is not listed in tools/README.md");
        CHECK(e.count.count(f) == 1);
    }
    for (const auto& [name, n] : e.count) {
        INFO("tools/README.md lists `" << name << "` " << n << " times");
        CHECK(files.count(name) == 1);
        CHECK(n == 1);
        // "`name`: what it does ...: how to run it", on the entry's one line
        const std::string& rest = e.rest.at(name);
        CHECK(rest.rfind(": ", 0) == 0);
        CHECK(rest.size() > 40);
        CHECK(rest.find('`') != std::string::npos);
    }
}

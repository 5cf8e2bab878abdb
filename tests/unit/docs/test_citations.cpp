// The code cites the project's contract as "spec §N" (docs/spec/shading.md) and "raster spec §N"
// (docs/spec/rasterization.md), and other pages by their path (docs/<page>.md). These tests
// keep every such citation pointing at something that exists in the repository.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

const fs::path kRoot = SANDREF_SOURCE_DIR;

std::string readText(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

// The C++ sources and headers of the project (fuzz harnesses, tests and tools included).
std::vector<fs::path> sourceFiles() {
    std::vector<fs::path> files;
    for (const char* dir : {"src", "include", "tests", "tools", "fuzz"}) {
        for (const auto& e : fs::recursive_directory_iterator(kRoot / dir)) {
            const std::string ext = e.path().extension().string();
            if (e.is_regular_file() && (ext == ".h" || ext == ".cpp")) {
                files.push_back(e.path());
            }
        }
    }
    return files;
}

// Section numbers of a page: "## 4. Diffuse" -> "4", "### 4.1 Contrast" -> "4.1".
std::set<std::string> sectionsOf(const fs::path& page) {
    std::set<std::string> s;
    std::istringstream in(readText(page));
    const std::regex heading(R"(^#+ (\d+(?:\.\d+)*)\.? )");
    for (std::string line; std::getline(in, line);) {
        std::smatch m;
        if (std::regex_search(line, m, heading)) {
            s.insert(m[1]);
        }
    }
    return s;
}

struct Citation {
    std::string file, section;
};

// Every "<prefix>§N" (and the second end of "§N-§M") in `files`; `rasterToo` selects the
// "raster spec" citations, otherwise the plain "spec" ones.
std::vector<Citation> citations(const std::vector<fs::path>& files, bool raster) {
    std::vector<Citation> out;
    const std::regex cite(R"((raster )?[Ss]pec §(\d+(?:\.\d+)*)(?:-§(\d+(?:\.\d+)*))?)");
    for (const fs::path& f : files) {
        const std::string text = readText(f);
        for (auto it = std::sregex_iterator(text.begin(), text.end(), cite);
             it != std::sregex_iterator(); ++it) {
            if ((*it)[1].matched != raster) {
                continue;
            }
            const std::string rel = fs::relative(f, kRoot).string();
            out.push_back({rel, (*it)[2]});
            if ((*it)[3].matched) {
                out.push_back({rel, (*it)[3]});
            }
        }
    }
    return out;
}

} // namespace

TEST_CASE("citations: every \"spec §N\" in the code is a section of docs/spec/shading.md",
          "[docs]") {
    const std::set<std::string> sections = sectionsOf(kRoot / "docs/spec/shading.md");
    REQUIRE(sections.count("4.2") == 1); // the page parses
    const std::vector<Citation> cited = citations(sourceFiles(), false);
    CHECK(cited.size() > 100);
    for (const Citation& c : cited) {
        INFO(c.file << " cites spec §" << c.section);
        CHECK(sections.count(c.section) == 1);
    }
}

TEST_CASE("citations: every \"raster spec §N\" is a section of docs/spec/rasterization.md",
          "[docs]") {
    const std::set<std::string> sections = sectionsOf(kRoot / "docs/spec/rasterization.md");
    REQUIRE(sections.count("4.7") == 1);
    const std::vector<Citation> cited = citations(sourceFiles(), true);
    CHECK(cited.size() >= 5);
    for (const Citation& c : cited) {
        INFO(c.file << " cites raster spec §" << c.section);
        CHECK(sections.count(c.section) == 1);
    }
}

TEST_CASE("citations: every docs/<page>.md the code names exists", "[docs]") {
    const std::regex page(R"(docs/[A-Za-z0-9_/-]+\.md)");
    std::size_t n = 0;
    for (const fs::path& f : sourceFiles()) {
        const std::string text = readText(f);
        for (auto it = std::sregex_iterator(text.begin(), text.end(), page);
             it != std::sregex_iterator(); ++it) {
            INFO(fs::relative(f, kRoot).string() << " names " << it->str());
            CHECK(fs::is_regular_file(kRoot / it->str()));
            ++n;
        }
    }
    CHECK(n > 20);
}

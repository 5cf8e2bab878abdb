// The code cites the project's contract as "spec §N" (docs/spec/shading.md) and "raster spec §N"
// (docs/spec/rasterization.md), and other pages by their path (docs/<page>.md). These tests
// keep every such citation pointing at something that exists in the repository.
#include <catch2/catch.hpp>

#include <cctype>

#include <filesystem>
#include <fstream>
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

// The C++ sources and headers of the project (fuzz harnesses, tests and tools included) and the
// GL port's shaders (shaders/*.glsl, .vert, .frag).
std::vector<fs::path> sourceFiles() {
    std::vector<fs::path> files;
    for (const char* dir : {"src", "include", "tests", "tools", "fuzz", "shaders"}) {
        for (const auto& e : fs::recursive_directory_iterator(kRoot / dir)) {
            const std::string ext = e.path().extension().string();
            if (e.is_regular_file() && (ext == ".h" || ext == ".cpp" || ext == ".glsl" ||
                                        ext == ".vert" || ext == ".frag")) {
                files.push_back(e.path());
            }
        }
    }
    return files;
}

// The section number "4", "4.1", ... at text[pos], or "" (plain scanning: <regex> trips a
// false -Wmaybe-uninitialized in GCC 12's sanitizer builds).
std::string sectionAt(const std::string& text, std::size_t pos) {
    std::size_t end = pos;
    while (end < text.size() &&
           (std::isdigit(static_cast<unsigned char>(text[end])) != 0 ||
            (text[end] == '.' && end + 1 < text.size() &&
             std::isdigit(static_cast<unsigned char>(text[end + 1])) != 0 && end > pos))) {
        ++end;
    }
    return text.substr(pos, end - pos);
}

// Section numbers of a page: "## 4. Diffuse" -> "4", "### 4.1 Contrast" -> "4.1".
std::set<std::string> sectionsOf(const fs::path& page) {
    std::set<std::string> s;
    std::istringstream in(readText(page));
    for (std::string line; std::getline(in, line);) {
        const std::size_t hashes = line.find_first_not_of('#');
        if (hashes == 0 || hashes == std::string::npos || line[hashes] != ' ') {
            continue;
        }
        const std::string n = sectionAt(line, hashes + 1);
        if (!n.empty()) {
            s.insert(n);
        }
    }
    return s;
}

struct Citation {
    std::string file, section;
};

// Every "spec §N" (and the second end of "§N-§M") in `files`: those preceded by "raster " when
// `raster`, the others otherwise.
std::vector<Citation> citations(const std::vector<fs::path>& files, bool raster) {
    std::vector<Citation> out;
    const std::string mark = "pec \xC2\xA7"; // "spec §" or "Spec §" (UTF-8 section sign)
    const std::string rasterPrefix = "raster ";
    for (const fs::path& f : files) {
        const std::string text = readText(f);
        const std::string rel = fs::relative(f, kRoot).string();
        for (std::size_t p = text.find(mark); p != std::string::npos; p = text.find(mark, p + 1)) {
            if (p == 0 || (text[p - 1] != 's' && text[p - 1] != 'S')) {
                continue;
            }
            const std::size_t s = p - 1;
            const bool isRaster =
                s >= rasterPrefix.size() &&
                text.compare(s - rasterPrefix.size(), rasterPrefix.size(), rasterPrefix) == 0;
            if (isRaster != raster) {
                continue;
            }
            std::size_t q = p + mark.size();
            const std::string first = sectionAt(text, q);
            if (first.empty()) {
                continue; // "spec §N" as a pattern in prose (this file), not a citation
            }
            out.push_back({rel, first});
            q += first.size();
            const std::string range = "-\xC2\xA7";
            if (text.compare(q, range.size(), range) == 0) {
                out.push_back({rel, sectionAt(text, q + range.size())});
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
    const auto pageChar = [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '/' || c == '-';
    };
    std::size_t n = 0;
    for (const fs::path& f : sourceFiles()) {
        const std::string text = readText(f);
        for (std::size_t p = text.find("docs/"); p != std::string::npos;
             p = text.find("docs/", p + 1)) {
            if (p > 0 && pageChar(text[p - 1])) {
                continue; // part of a longer path such as "other/docs/"
            }
            std::size_t e = p + 5;
            while (e < text.size() && pageChar(text[e])) {
                ++e;
            }
            if (text.compare(e, 3, ".md") != 0) {
                continue;
            }
            const std::string page = text.substr(p, e + 3 - p);
            INFO(fs::relative(f, kRoot).string() << " names " << page);
            CHECK(fs::is_regular_file(kRoot / page));
            ++n;
        }
    }
    CHECK(n > 20);
}

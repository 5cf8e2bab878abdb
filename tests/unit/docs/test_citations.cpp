// The code cites the project's contract as "spec §N" (docs/spec/shading.md) and "raster spec §N"
// (docs/spec/rasterization.md), and other pages by their path (docs/<page>.md), often with the
// name of a section: `docs/<page>.md, "Heading"`. These tests keep every such citation pointing
// at something that exists in the repository.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cctype>
#include <cstddef>

#include <filesystem>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "doc_files.h"

namespace fs = std::filesystem;
using sandref::test::kRoot;
using sandref::test::readText;

namespace {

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

bool pathChar(char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '/' || c == '-';
}

// The end of the page path "docs/<page>.md" at text[p], or npos (no such path there, or part of
// a longer path such as "other/docs/").
std::size_t pageEnd(const std::string& text, std::size_t p) {
    if (text.compare(p, 5, "docs/") != 0 || (p > 0 && pathChar(text[p - 1]))) {
        return std::string::npos;
    }
    std::size_t e = p + 5;
    while (e < text.size() && pathChar(text[e])) {
        ++e;
    }
    return text.compare(e, 3, ".md") == 0 ? e + 3 : std::string::npos;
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

TEST_CASE("citations: every docs/<page>.md the code, docs and scripts name exists", "[docs]") {
    std::size_t n = 0;
    for (const fs::path& f : sandref::test::projectTextFiles()) {
        const std::string text = readText(f);
        for (std::size_t p = text.find("docs/"); p != std::string::npos;
             p = text.find("docs/", p + 1)) {
            const std::size_t e = pageEnd(text, p);
            if (e == std::string::npos) {
                continue;
            }
            const std::string page = text.substr(p, e - p);
            INFO(fs::relative(f, kRoot).string() << " names " << page);
            CHECK(fs::is_regular_file(kRoot / page));
            ++n;
        }
    }
    CHECK(n > 20);
}

namespace {

// A section named in a citation: `docs/<page>.md, "Name"`, `docs/<page>.md ("Name")` or
// `docs/<page>.md "Name"` (the name may continue on the next comment line), and in Markdown
// `[page.md](page.md), "Name"` with the page relative to the citing file.
struct HeadingCitation {
    fs::path page; // relative to the source root
    std::string name;
    std::size_t line = 0;
};

// Skips blanks, and at a line break the next line's indentation and comment mark (//, #, *).
std::size_t skipGap(const std::string& t, std::size_t q) {
    while (q < t.size()) {
        if (t[q] == ' ' || t[q] == '\t') {
            ++q;
        } else if (t[q] == '\n') {
            ++q;
            while (q < t.size() && (t[q] == ' ' || t[q] == '\t')) {
                ++q;
            }
            if (t.compare(q, 2, "//") == 0) {
                q += 2;
            } else if (q < t.size() && (t[q] == '#' || t[q] == '*')) {
                ++q;
            }
        } else {
            break;
        }
    }
    return q;
}

// The quoted name at t[q] == '"', its line breaks and comment marks folded into one space, or
// nothing when the quote does not open a name (a letter, digit or backtick) within 160 chars.
std::optional<std::string> quotedName(const std::string& t, std::size_t q) {
    if (q + 1 >= t.size() || t[q] != '"' ||
        (std::isalnum(static_cast<unsigned char>(t[q + 1])) == 0 && t[q + 1] != '`')) {
        return std::nullopt;
    }
    std::string name;
    for (std::size_t i = q + 1; i < t.size() && i < q + 160;) {
        if (t[i] == '"') {
            return name;
        }
        if (t[i] == '\n') {
            i = skipGap(t, i);
            name += ' ';
            continue;
        }
        name += t[i++];
    }
    return std::nullopt;
}

std::vector<HeadingCitation> headingCitations(const std::string& t, const fs::path& file) {
    std::vector<HeadingCitation> out;
    const bool markdown = file.extension() == ".md";
    for (std::size_t p = 0; p < t.size(); ++p) {
        fs::path page;
        std::size_t q = 0;
        if (const std::size_t e = pageEnd(t, p); e != std::string::npos) {
            page = t.substr(p, e - p);
            q = e;
        } else if (markdown && t.compare(p, 2, "](") == 0) {
            std::size_t end = p + 2;
            while (end < t.size() && (pathChar(t[end]) || t[end] == '.')) {
                ++end;
            }
            if (end - p < 6 || t.compare(end - 3, 3, ".md") != 0 || end >= t.size() ||
                t[end] != ')') {
                continue;
            }
            const fs::path target = t.substr(p + 2, end - p - 2);
            page = fs::relative(file.parent_path() / target, kRoot).lexically_normal();
            q = end + 1;
        } else {
            continue;
        }
        if (q < t.size() && t[q] == '`') {
            ++q;
        }
        if (q < t.size() && t[q] == ',') {
            ++q;
        }
        q = skipGap(t, q);
        if (q < t.size() && t[q] == '(') {
            q = skipGap(t, q + 1);
        }
        if (const std::optional<std::string> name = quotedName(t, q)) {
            const auto line = static_cast<std::size_t>(
                std::count(t.begin(), t.begin() + static_cast<std::ptrdiff_t>(p), '\n') + 1);
            out.push_back({page, *name, line});
        }
    }
    return out;
}

// A heading as citations name it: backticks dropped, the section number ("5. ", "2.3 ") left
// out, blanks folded.
std::string headingKey(const std::string& s) {
    std::string out;
    for (char c : s) {
        if (c == '`') {
            continue;
        }
        if (c == ' ' || c == '\t') {
            if (!out.empty() && out.back() != ' ') {
                out += ' ';
            }
        } else {
            out += c;
        }
    }
    while (!out.empty() && out.back() == ' ') {
        out.pop_back();
    }
    std::size_t d = 0;
    while (d < out.size() &&
           (std::isdigit(static_cast<unsigned char>(out[d])) != 0 || out[d] == '.')) {
        ++d;
    }
    if (d > 0 && d < out.size() && out[d] == ' ') {
        out.erase(0, d + 1);
    }
    return out;
}

// The sections of a Markdown page: its headings (outside code blocks) and its run-in headings,
// a paragraph or list item that opens with a bold label ("**Trilinear**: ...").
std::vector<std::string> headingsOf(const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    bool code = false;
    for (std::string line; std::getline(in, line);) {
        if (line.rfind("```", 0) == 0) {
            code = !code;
            continue;
        }
        if (code) {
            continue;
        }
        const std::size_t hashes = line.find_first_not_of('#');
        if (hashes != 0 && hashes != std::string::npos && line[hashes] == ' ') {
            out.push_back(headingKey(line.substr(hashes + 1)));
            continue;
        }
        const std::size_t b = line.rfind("- **", 0) == 0 ? 4 : line.rfind("**", 0) == 0 ? 2 : 0;
        const std::size_t e = b == 0 ? std::string::npos : line.find("**", b);
        if (e != std::string::npos && e > b) {
            std::string label = line.substr(b, e - b);
            while (!label.empty() && (label.back() == '.' || label.back() == ':')) {
                label.pop_back();
            }
            out.push_back(headingKey(label));
        }
    }
    return out;
}

// A citation may name a heading in full or by its opening words: "Regions" names "Regions and
// worst pixels", "Depth" names "Depth: `--depth`".
bool namesHeading(const std::string& name, const std::vector<std::string>& headings) {
    const std::string key = headingKey(name);
    for (const std::string& h : headings) {
        if (h == key) {
            return true;
        }
        if (!key.empty() && h.size() > key.size() && h.compare(0, key.size(), key) == 0 &&
            std::string(" :,(").find(h[key.size()]) != std::string::npos) {
            return true;
        }
    }
    return false;
}

} // namespace

TEST_CASE("citations: the forms of a heading citation are all read", "[docs]") {
    // Pages that exist, so that the test above passes on this file too.
    const std::string text =
        "// a (docs/probe.md, \"One\") b docs/relight.md (\"Two words\") c\n"
        "// docs/suites.md,\n//   \"Three `x`\" and docs/export.md \"Four,\n"
        "// five\" docs/regions.md. \"not cited\" docs/sampling.md, \", \" docs/textures.md\n";
    const std::vector<HeadingCitation> c = headingCitations(text, kRoot / "src/x.cpp");
    REQUIRE(c.size() == 4);
    CHECK((c[0].page == "docs/probe.md" && c[0].name == "One" && c[0].line == 1));
    CHECK((c[1].page == "docs/relight.md" && c[1].name == "Two words"));
    CHECK((c[2].page == "docs/suites.md" && c[2].name == "Three `x`" && c[2].line == 2));
    CHECK((c[3].page == "docs/export.md" && c[3].name == "Four, five" && c[3].line == 3));

    const std::string md = "See [compare.md](compare.md), \"Profiles\", and [x](../README.md).\n";
    const std::vector<HeadingCitation> m = headingCitations(md, kRoot / "docs/gpu-porting.md");
    REQUIRE(m.size() == 1);
    CHECK((m[0].page == "docs/compare.md" && m[0].name == "Profiles"));

    const std::vector<std::string> h =
        headingsOf("# Title\n## 5. Meshes\n```\n## not a heading\n```\n### Depth: `--depth`\n"
                   "**Height field** (`buildHeightField`): ...\n- **LOD**: ...\n");
    CHECK(h ==
          std::vector<std::string>{"Title", "Meshes", "Depth: --depth", "Height field", "LOD"});
    CHECK(namesHeading("Meshes", h));
    CHECK(namesHeading("Depth", h));
    CHECK(namesHeading("Depth: `--depth`", h));
    CHECK_FALSE(namesHeading("Mesh", h));    // not a whole word of the heading
    CHECK_FALSE(namesHeading("5. Mesh", h)); // nor with its number
    CHECK_FALSE(namesHeading("not a heading", h));
}

TEST_CASE("citations: every heading a citation of docs/<page>.md names is in that page", "[docs]") {
    std::size_t n = 0;
    for (const fs::path& f : sandref::test::projectTextFiles()) {
        for (const HeadingCitation& c : headingCitations(readText(f), f)) {
            INFO(fs::relative(f, kRoot).string()
                 << ":" << c.line << " cites " << c.page.string() << ", \"" << c.name << "\"");
            const bool exists = fs::is_regular_file(kRoot / c.page);
            CHECK(exists);
            CHECK((exists && namesHeading(c.name, headingsOf(readText(kRoot / c.page)))));
            ++n;
        }
    }
    CHECK(n > 100);
}

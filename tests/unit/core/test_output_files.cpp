// OutputSet: outputs replace their targets all together or not at all.
#include <filesystem>
#include <fstream>
#include <string>

#include <catch2/catch.hpp>

#include "sandref/core/error.h"
#include "sandref/core/output_files.h"
#include "support/cli.h"
#include "support/errors.h"

namespace fs = std::filesystem;
using namespace sandref;
using sandref::test::anyErrorOf;
using sandref::test::listFolder;
using sandref::test::slurp;
using sandref::test::tempDir;

TEST_CASE("OutputSet: commit replaces every target together", "[core][outputs]") {
    const fs::path d = tempDir("outset-commit");
    std::ofstream(d / "a.txt") << "old a";
    {
        OutputSet outs;
        const std::string ta = outs.add((d / "a.txt").string());
        const std::string tb = outs.add((d / "b.txt").string());
        CHECK(fs::path(ta).parent_path() == d);
        CHECK(fs::path(ta).extension() == ".txt");
        CHECK(fs::exists(ta));
        CHECK(fs::file_size(ta) == 0);
        writeFileChecked(ta, "new a", "test file");
        writeFileChecked(tb, "new b", "test file");
        CHECK(slurp(d / "a.txt") == "old a"); // nothing replaced before commit
        outs.commit();
    }
    CHECK(slurp(d / "a.txt") == "new a");
    CHECK(slurp(d / "b.txt") == "new b");
    CHECK(listFolder(d) == std::vector<std::string>{"a.txt", "b.txt"});
}

TEST_CASE("OutputSet: an abandoned set removes its temporaries", "[core][outputs]") {
    const fs::path d = tempDir("outset-abandon");
    std::ofstream(d / "a.txt") << "old a";
    const std::string msg = anyErrorOf([&] {
        OutputSet outs;
        writeFileChecked(outs.add((d / "a.txt").string()), "new a", "test file");
        (void)outs.add((d / "b.txt").string());
        throw RenderError("the second output failed");
    });
    CHECK(msg == "the second output failed");
    CHECK(slurp(d / "a.txt") == "old a");
    CHECK(listFolder(d) == std::vector<std::string>{"a.txt"});
}

TEST_CASE("OutputSet: a failed rename puts back every file already replaced", "[core][outputs]") {
    const fs::path d = tempDir("outset-rollback");
    std::ofstream(d / "a.txt") << "old a";
    OutputSet outs;
    std::ofstream(d / "b.txt") << "old b";
    writeFileChecked(outs.add((d / "a.txt").string()), "new a", "test file");
    const std::string tb = outs.add((d / "b.txt").string());
    writeFileChecked(tb, "new b", "test file");
    // Something removes the second temporary before the commit: its rename(2) fails after the
    // first target was already replaced.
    fs::remove(tb);
    const std::string msg = anyErrorOf([&] { outs.commit(); });
    CHECK(msg == (d / "b.txt").string() + ": cannot write output file: No such file or directory");
    CHECK(slurp(d / "a.txt") == "old a");
    CHECK(slurp(d / "b.txt") == "old b");
    CHECK(listFolder(d) == std::vector<std::string>{"a.txt", "b.txt"});
}

TEST_CASE("OutputSet: refuses folders, missing folders and one file twice", "[core][outputs]") {
    const fs::path d = tempDir("outset-refuse");
    fs::create_directory(d / "dir.txt");
    OutputSet outs;
    CHECK(anyErrorOf([&] { (void)outs.add((d / "dir.txt").string()); }) ==
          (d / "dir.txt").string() + ": is a folder");
    CHECK(anyErrorOf([&] { (void)outs.add((d / "no" / "x.txt").string()); }) ==
          (d / "no" / "x.txt").string() + ": output folder '" + (d / "no").string() +
              "' does not exist");
    (void)outs.add((d / "x.txt").string());
    CHECK(anyErrorOf([&] { (void)outs.add((d / "." / "x.txt").string()); }) ==
          (d / "." / "x.txt").string() + ": names the same file as the output '" +
              (d / "x.txt").string() + "'");
    CHECK(outs.size() == 1);
}

TEST_CASE("OutputSet: a temporary name already taken is skipped, never reused", "[core][outputs]") {
    const fs::path d = tempDir("outset-taken");
    // Occupy the first temporary name this process would pick, as a folder.
    const std::string first = ".a.tmp" + std::to_string(::getpid()) + "-0.txt";
    fs::create_directory(d / first);
    OutputSet outs;
    const std::string t = outs.add((d / "a.txt").string());
    CHECK(fs::path(t).filename() == ".a.tmp" + std::to_string(::getpid()) + "-1.txt");
    writeFileChecked(t, "new", "test file");
    outs.commit();
    CHECK(slurp(d / "a.txt") == "new");
    CHECK(fs::is_directory(d / first));
}

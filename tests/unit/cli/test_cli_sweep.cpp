// `sandref bench --sweep`: the points and rows it writes, the Pareto marks, the truth cache, the
// determinism check of the thread and tile points, and its refusals.
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "support/cli.h"

using namespace sandref::test;
namespace fs = std::filesystem;

namespace {

std::vector<std::map<std::string, std::string>> readCsv(const fs::path& p) {
    std::stringstream ss(slurp(p));
    std::string line;
    std::getline(ss, line);
    std::vector<std::string> header;
    {
        std::stringstream hs(line);
        std::string h;
        while (std::getline(hs, h, ',')) {
            header.push_back(h);
        }
    }
    std::vector<std::map<std::string, std::string>> rows;
    while (std::getline(ss, line)) {
        std::stringstream ls(line);
        std::string v;
        std::map<std::string, std::string> row;
        for (const std::string& h : header) {
            std::getline(ls, v, ',');
            row[h] = v;
        }
        rows.push_back(row);
    }
    return rows;
}

} // namespace

TEST_CASE("cli sweep: points, rows, Pareto front and the truth cache", "[cli][sweep]") {
    const fs::path d = tempDir("sweep");
    const std::string args = "bench " + kSource +
                             "/scenes/dunes.json --width 48 --height 27 --sweep --sweep-spp 1,4 "
                             "--sweep-sampling perMap,trilinear --sweep-precision float,double "
                             "--sweep-threads 1,2 --sweep-tiles 16,32 --truth-spp 16 --runs 1 "
                             "--out " +
                             (d / "out").string() + " --cache " + (d / "cache").string();
    Run r = run(args, d);
    REQUIRE(r.status == 0);
    CHECK(r.err.find("truth: rendering 16 samples per pixel") != std::string::npos);
    CHECK(r.err.find("[12/13] spp 1, perMap, float, threads all, tile 32") != std::string::npos);
    const auto rows = readCsv(d / "out" / "sweep.csv");
    // 2 x 2 x 2 grid points + 2 thread counts + 2 tile sizes, one row per layer: beauty and the
    // four layers the default scene enables.
    REQUIRE(rows.size() == 12 * 5);
    std::map<std::string, int> axes, precisions;
    for (const auto& row : rows) {
        axes[row.at("axis")] += row.at("layer") == "beauty" ? 1 : 0;
        precisions[row.at("precision")] += row.at("layer") == "beauty" ? 1 : 0;
        CHECK(row.at("identical_to_baseline") == "1");
        CHECK(std::stod(row.at("time_ms_min")) <= std::stod(row.at("time_ms_median")));
        CHECK(std::stod(row.at("time_ms_median")) <= std::stod(row.at("time_ms_max")));
        CHECK(std::stod(row.at("rmse")) <= std::stod(row.at("max_abs")));
        CHECK(std::stod(row.at("p99_9_abs")) <= std::stod(row.at("max_abs")));
    }
    CHECK(axes == std::map<std::string, int>{{"grid", 8}, {"threads", 2}, {"tile", 2}});
    CHECK(precisions == std::map<std::string, int>{{"float", 8}, {"double", 4}});

    // The JSON holds the same points; the Pareto marks follow the dominance rule on
    // (median time, beauty RMSE) over the grid points.
    const nlohmann::json j = nlohmann::json::parse(slurp(d / "out" / "sweep.json"));
    CHECK(j["truth"]["samplesPerPixel"] == 16);
    CHECK(j["truth"]["cached"] == false);
    CHECK(j["truth"]["precision"] == "double");
    const auto& pts = j["points"];
    REQUIRE(pts.size() == 12);
    int front = 0;
    for (const auto& a : pts) {
        if (a["axis"] != "grid") {
            CHECK(a["pareto"] == false);
            continue;
        }
        bool dominated = false;
        for (const auto& b : pts) {
            if (&a == &b || b["axis"] != "grid") {
                continue;
            }
            const double ta = a["timeMs"]["median"], tb = b["timeMs"]["median"];
            const double ea = a["errors"]["beauty"]["rmse"], eb = b["errors"]["beauty"]["rmse"];
            dominated = dominated || (tb <= ta && eb <= ea && (tb < ta || eb < ea));
        }
        CHECK(a["pareto"] == !dominated);
        front += dominated ? 0 : 1;
    }
    CHECK(front >= 1);
    // More samples are closer to the truth (4 of its 16 samples are the 4-sample points' own).
    CHECK(pts[2]["errors"]["beauty"]["rmse"].get<double>() <
          pts[0]["errors"]["beauty"]["rmse"].get<double>());
    // The double points (4..7) follow the float ones (0..3): float's own error is far below the
    // sampling error each point has against the truth.
    for (std::size_t i = 0; i < 4; ++i) {
        CHECK(pts[i]["precision"] == "float");
        CHECK(pts[i + 4]["precision"] == "double");
        const double f = pts[i]["errors"]["beauty"]["rmse"],
                     dbl = pts[i + 4]["errors"]["beauty"]["rmse"];
        CHECK(std::abs(dbl - f) < 0.02 * f);
    }
    // The thread and tile points render the baseline's image: the same errors.
    for (std::size_t i = 8; i < 12; ++i) {
        CHECK(pts[i]["errors"]["beauty"]["rmse"] == pts[0]["errors"]["beauty"]["rmse"]);
    }

    // A second sweep reads the cached truth and measures the same errors.
    r = run(args, d);
    REQUIRE(r.status == 0);
    CHECK(r.err.find("truth: cached ") != std::string::npos);
    const nlohmann::json j2 = nlohmann::json::parse(slurp(d / "out" / "sweep.json"));
    CHECK(j2["truth"]["cached"] == true);
    for (std::size_t i = 0; i < 12; ++i) {
        CHECK(j2["points"][i]["errors"] == pts[i]["errors"]);
    }
}

TEST_CASE("cli sweep: bad lists are refused before anything is rendered", "[cli][sweep]") {
    const fs::path d = tempDir("sweep-bad");
    const std::string base = "bench " + kSource + "/scenes/dunes.json --width 16 --height 9 " +
                             "--sweep --out " + (d / "out").string() + " --cache " +
                             (d / "cache").string();
    Run r = run(base + " --sweep-spp 1,3", d);
    CHECK(r.status == 2);
    CHECK(r.err == "sandref: error: --sweep-spp: must be a power of two (got 3)\n");
    r = run(base + " --sweep-sampling perMap,aniso3", d);
    CHECK(r.status == 2);
    CHECK(r.err.rfind("sandref: error: --sweep-sampling: unknown value 'aniso3'", 0) == 0);
    r = run(base + " --sweep-precision float,half", d);
    CHECK(r.status == 2);
    CHECK(r.err.find("--sweep-precision") != std::string::npos);
    CHECK(r.err.find("half") != std::string::npos);
    r = run(base + " --sweep-tiles 16,,32", d);
    CHECK(r.status == 2);
    CHECK(r.err == "sandref: error: --sweep-tiles: empty item in '16,,32'\n");
    CHECK_FALSE(fs::exists(d / "cache"));
    CHECK_FALSE(fs::exists(d / "out" / "sweep.csv"));
}

TEST_CASE("cli sweep: a cache that cannot be written only costs the cache", "[cli][sweep]") {
    const fs::path d = tempDir("sweep-nocache");
    // A file where the cache folder should be: it can be neither made nor written.
    {
        std::ofstream f(d / "cache");
        f << "not a folder";
    }
    const Run r = run("bench " + kSource +
                          "/scenes/dunes.json --width 16 --height 9 --sweep --sweep-spp 1 "
                          "--sweep-sampling perMap --sweep-threads 1 --sweep-tiles 16 "
                          "--truth-spp 4 --runs 1 --out " +
                          (d / "out").string() + " --cache " + (d / "cache").string(),
                      d);
    CHECK(r.status == 0);
    CHECK(r.err.find("sandref: warning: the truth image is not cached: ") != std::string::npos);
    CHECK(fs::is_regular_file(d / "out" / "sweep.csv"));
    CHECK(slurp(d / "cache") == "not a folder");
}

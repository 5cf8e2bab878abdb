// The HTML report and JUnit XML of a comparison (report_html.h).
#include "sandref/compare/report_html.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <span>
#include <sstream>

#include <nlohmann/json.hpp>
#include <openssl/evp.h>

#include "report_display.h"
#include "report_page.h"
#include "sandref/core/parallel.h"

namespace sandref::compare {

using namespace detail; // the page's fixed parts and the layers' displays

namespace {

std::string g(double v) {
    if (std::isnan(v)) {
        return "nan";
    }
    if (std::isinf(v)) {
        return v > 0 ? "inf" : "-inf";
    }
    char b[32];
    std::snprintf(b, sizeof b, "%.4g", v);
    return b;
}

std::string percent(std::size_t part, std::size_t whole) {
    return whole ? g(100.0 * static_cast<double>(part) / static_cast<double>(whole)) : "0";
}

// A word safe for a shell as it is, or the text in single quotes.
std::string shellWord(const std::string& s) {
    const bool plain = !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) ||
               std::string_view("/._-+=:,").find(c) != std::string_view::npos;
    });
    if (plain) {
        return s;
    }
    std::string q = "'";
    for (const char c : s) {
        q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    }
    return q + "'";
}

// The probe command line of a pixel (docs/compare.md, "Regions"), as Report::worst gives it.
std::string probeCommand(const Report& r, int x, int y) {
    return "sandref probe --like " + shellWord(r.ref) + " " + std::to_string(x) + " " +
           std::to_string(y) + " --test " + shellWord(r.test);
}

struct LayerView {
    const LayerStats* stats = nullptr;
    LayerDisplay display;
    MapScale scale;
    bool testSame = false; // the test shows exactly as the reference
    // Role ("ref", ...) and the index of its PNG among the report's images (one all-black map
    // is encoded once, however many layers show it).
    std::vector<std::pair<std::string, std::size_t>> images;
};

} // namespace

std::string xmlEscape(std::string_view s) {
    static const std::string_view kReplacement = "\xEF\xBF\xBD"; // U+FFFD
    std::string out;
    out.reserve(s.size() + s.size() / 8);
    for (std::size_t i = 0; i < s.size();) {
        const auto c = static_cast<unsigned char>(s[i]);
        if (c < 0x80) {
            switch (c) {
            case '&': out += "&amp;"; break;
            case '<': out += "&lt;"; break;
            case '>': out += "&gt;"; break;
            case '"': out += "&quot;"; break;
            case '\'': out += "&#39;"; break;
            case '\t': out += "&#9;"; break;
            case '\n': out += "&#10;"; break;
            case '\r': out += "&#13;"; break;
            default:
                if (c < 0x20 || c == 0x7f) {
                    out += kReplacement;
                } else {
                    out += static_cast<char>(c);
                }
            }
            ++i;
            continue;
        }
        // A UTF-8 sequence: its length from the lead byte, then continuation bytes, no overlong
        // forms, no surrogates, nothing above U+10FFFF.
        const std::size_t len = c >= 0xF0 ? 4 : c >= 0xE0 ? 3 : c >= 0xC2 ? 2 : 0;
        bool ok = len > 0 && c <= 0xF4 && i + len <= s.size();
        std::uint32_t cp = len == 2 ? c & 0x1Fu : len == 3 ? c & 0x0Fu : c & 0x07u;
        for (std::size_t k = 1; ok && k < len; ++k) {
            const auto b = static_cast<unsigned char>(s[i + k]);
            ok = (b & 0xC0) == 0x80;
            cp = cp << 6 | (b & 0x3Fu);
        }
        ok = ok && !(len == 3 && (cp < 0x800 || (cp >= 0xD800 && cp <= 0xDFFF))) &&
             !(len == 4 && (cp < 0x10000 || cp > 0x10FFFF)) && cp != 0xFFFE && cp != 0xFFFF;
        if (ok) {
            out.append(s.substr(i, len));
            i += len;
        } else {
            out += kReplacement;
            ++i;
        }
    }
    return out;
}

namespace {

// Appends base64(bytes) to `out`, encoded in place.
void appendBase64(std::string& out, std::string_view bytes) {
    const std::size_t at = out.size();
    out.resize(at + 4 * ((bytes.size() + 2) / 3) + 1);
    const int n = EVP_EncodeBlock(reinterpret_cast<unsigned char*>(out.data() + at),
                                  reinterpret_cast<const unsigned char*>(bytes.data()),
                                  static_cast<int>(bytes.size()));
    out.resize(at + static_cast<std::size_t>(n));
}

} // namespace

std::string base64(std::string_view bytes) {
    std::string out;
    appendBase64(out, bytes);
    return out;
}

std::string LayerDisplay::describe() const {
    if (color) {
        return "shown as stored when display-encoded, else linear clamped to [0, 1] and "
               "sRGB-encoded; NaN/Inf magenta";
    }
    return "channels as R, G, B (one: grey), linear from " + g(lo) + " (black) to " + g(hi) +
           " (white), not sRGB-encoded; NaN/Inf magenta";
}

std::string reportHtml(const Report& r, const Image& ref, const Image& test,
                       const HtmlOptions& opt) {
    using nlohmann::ordered_json;
    const int W = r.width, H = r.height;
    auto uriOf = [](const RgbImage& img) {
        return "data:image/png;base64," + base64(encodeMapPng("HTML report", "report image", img));
    };
    const std::size_t layers = r.layers.size();
    std::vector<LayerView> views(layers);
    std::vector<const LayerStats*> stats(layers);
    std::vector<const std::vector<std::string>*> refNames(layers), testNames(layers);
    for (std::size_t i = 0; i < layers; ++i) {
        stats[i] = &r.layers[i];
        refNames[i] = &r.layers[i].channels;
        testNames[i] = &r.layers[i].testChannels;
    }
    // What needs a pass over whole images is done for every layer in one pass (the ranges of
    // the non-colour layers, the display images, the error maps), rather than once per layer.
    const std::vector<LayerDisplay> displays = layerDisplays(ref, test, stats);
    std::vector<RgbImage> refShown = displayImages(ref, refNames, displays);
    std::vector<RgbImage> testShown = displayImages(test, testNames, displays);
    std::vector<Buffer<float>> maps = layerErrorMaps(r, ref, test, stats);
    // A map that is 0 everywhere (an error map, or the FLIP map of an equal layer) shows as
    // heatColor(0) on every pixel whatever its scale: that image is encoded once.
    const auto allZero = [](const std::vector<float>& m) {
        return std::all_of(m.begin(), m.end(), [](float v) { return v == 0.0f; });
    };
    std::vector<std::uint8_t> flipZero(layers, 0);
    parallelFor(std::size_t(0), layers, [&](std::size_t i) {
        flipZero[i] = !r.layers[i].flipMap.empty() && allZero(r.layers[i].flipMap) ? 1 : 0;
    });
    const bool anyZero =
        std::any_of(maps.begin(), maps.end(), [](const Buffer<float>& m) { return m.empty(); }) ||
        std::any_of(flipZero.begin(), flipZero.end(), [](std::uint8_t z) { return z != 0; });
    Buffer<float> zeros; // the map of a layer that maps[i] gives empty, for its scale
    std::string zeroPng;
    if (anyZero) {
        zeros.resize(static_cast<std::size_t>(W) * static_cast<std::size_t>(H), 0.0f);
        zeroPng = encodeMapPng("HTML report", "report image", heatmapImage(zeros, W, H, 1.0));
    }
    // Each layer's images encoded on a worker thread, its pixels let go once encoded.
    std::vector<std::vector<std::string>> pngs(layers);
    parallelFor(std::size_t(0), layers, [&](std::size_t i) {
        LayerView& v = views[i];
        const LayerStats& l = r.layers[i];
        v.stats = &l;
        v.display = displays[i];
        const auto add = [&](const char* role, std::string png) {
            v.images.emplace_back(role, pngs[i].size());
            pngs[i].push_back(std::move(png));
        };
        const auto encode = [](const RgbImage& img) {
            return encodeMapPng("HTML report", "report image", img);
        };
        add("ref", encode(refShown[i]));
        v.testSame = refShown[i].rgb == testShown[i].rgb; // then stored once, as the reference
        if (!v.testSame) {
            add("test", encode(testShown[i]));
        }
        refShown[i] = RgbImage();
        testShown[i] = RgbImage();
        const bool zero = maps[i].empty();
        const std::span<const float> m = zero ? std::span<const float>(zeros) : maps[i];
        if (opt.heatmapMax > 0.0) {
            v.scale.top = opt.heatmapMax;
            v.scale.given = true;
        } else {
            v.scale = robustScale(m, l.failMask);
        }
        add("heat", zero ? std::string() : encode(heatmapImage(m, W, H, v.scale.top)));
        maps[i] = Buffer<float>();
        add("bar", encode(colorBarImage(v.scale.top, false)));
        if (!l.flipMap.empty()) {
            add("flip",
                flipZero[i] != 0 ? std::string() : encode(heatmapImage(l.flipMap, W, H, 1.0)));
        }
    });
    const bool anyFlip = std::any_of(r.layers.begin(), r.layers.end(),
                                     [](const LayerStats& l) { return !l.flipMap.empty(); });
    const std::string flipBar = anyFlip ? uriOf(colorBarImage(1.0, false)) : std::string();

    ordered_json data;
    data["width"] = W;
    data["height"] = H;
    data["layers"] = ordered_json::array();
    for (const LayerView& v : views) {
        char scale[96];
        std::snprintf(scale, sizeof scale, "0 to %s (%s)", g(v.scale.top).c_str(),
                      v.scale.describe().c_str());
        data["layers"].push_back({{"name", v.stats->name},
                                  {"flip", !v.stats->flipMap.empty()},
                                  {"testSame", v.testSame},
                                  {"scale", scale},
                                  {"display", v.display.describe()}});
    }
    std::string json = data.dump();
    for (std::size_t p = 0; (p = json.find("</", p)) != std::string::npos; p += 3) {
        json.replace(p, 2, "<\\/"); // a JSON string may not close the <script>
    }

    const std::string status = statusName(r.status);
    std::ostringstream o;
    o << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      << "<meta name=\"viewport\" content=\"width=device-width\">\n"
      << "<link rel=\"icon\" href=\"data:,\">\n<title>sandref diff: " << status << " &#8212; "
      << xmlEscape(r.ref) << " vs " << xmlEscape(r.test) << "</title>\n<style>"
      << detail::kReportCss << "</style>\n</head>\n<body>\n";
    o << "<h1>sandref diff <span class=\"" << status << "\">" << status << "</span></h1>\n"
      << "<p>reference <code>" << xmlEscape(r.ref) << "</code>, test <code>" << xmlEscape(r.test)
      << "</code>, " << W << "&#215;" << H << " pixels";
    if (r.covered > 0) {
        o << ", " << r.covered << " judged";
    }
    o << "</p>\n";
    if (!r.profile.empty()) {
        o << "<p>profile <code>" << xmlEscape(r.profile) << "</code>: " << xmlEscape(r.rule)
          << "</p>\n";
    } else if (!r.rule.empty()) {
        o << "<p>rule: " << xmlEscape(r.rule) << "</p>\n";
    }

    // The metrics, one row per layer as the text table has them.
    o << "<h2>Metrics</h2>\n<table id=\"metrics\">\n<tr><th>layer</th><th>values</th>"
      << "<th>mean|d|</th><th>rmse</th><th>max|d|</th><th>at (x,y) channel</th><th>fail %</th>"
      << "<th>FLIP</th><th>regions</th><th>status</th></tr>\n";
    auto row = [&](const LayerStats& s) {
        const std::string at = s.max.x < 0 ? "-"
                                           : "(" + std::to_string(s.max.x) + "," +
                                                 std::to_string(s.max.y) + ") " + s.max.channel;
        std::string regions = "-";
        if (s.regions) {
            regions = std::to_string(s.regions->regions) + " (largest " +
                      std::to_string(s.regions->largest) + ", isolated " +
                      std::to_string(s.regions->isolated) + ")";
        }
        const std::string st = statusName(s.status);
        o << "<tr><td>" << xmlEscape(s.name) << "</td><td>" << s.values << "</td><td>"
          << g(s.meanAbs) << "</td><td>" << g(s.rmse) << "</td><td>" << g(s.max.error)
          << "</td><td class=\"l\">" << xmlEscape(at) << "</td><td>" << percent(s.failed, s.values)
          << "</td><td>" << (s.flip ? g(s.flip->pooled.mean) : "-") << "</td><td>"
          << xmlEscape(regions) << "</td><td class=\"" << st << "\">" << st << "</td></tr>\n";
    };
    for (const LayerStats& l : r.layers) {
        row(l);
    }
    row(r.overall);
    o << "</table>\n<ul id=\"reasons\">\n";
    for (const LayerStats& l : r.layers) {
        for (const std::string& why : l.reasons) {
            o << "<li><span class=\""
              << (l.status == Status::Fail ? "FAIL\">fail" : "WARNING\">warning") << "</span> "
              << xmlEscape(l.name) << ": " << xmlEscape(why) << "</li>\n";
        }
        for (const std::string& n : l.notes) {
            o << "<li>note: " << xmlEscape(l.name) << ": " << xmlEscape(n) << "</li>\n";
        }
    }
    o << "</ul>\n";

    // The viewer: one set of linked panes, the selected layer's images copied into them.
    o << "<h2 id=\"viewer\">Images</h2>\n<div class=\"controls\">layer <select id=\"layer\">";
    for (std::size_t i = 0; i < views.size(); ++i) {
        o << "<option value=\"" << i << "\">" << xmlEscape(views[i].stats->name) << "</option>";
    }
    o << "</select> <button data-mode=\"toggle\">toggle</button><button data-mode=\"swipe\">"
      << "swipe</button><button data-mode=\"side\">side by side</button> zoom <button "
      << "id=\"zout\">&#8722;</button><span id=\"zoom\"></span><button id=\"zin\">+</button>"
      << "<button id=\"zfit\">fit</button> <span id=\"pos\"></span></div>\n"
      << "<p class=\"label\" id=\"lbl-display\"></p>\n<div class=\"panes\">\n";
    // A pane: a stage holding `images` (and the region box), then its label.
    auto pane = [&](const std::string& id, const std::string& content, const std::string& label) {
        o << "<div class=\"pane\" id=\"pane-" << id << "\"><div class=\"stage\" id=\"st-" << id
          << "\">" << content << "<div class=\"box\" hidden></div></div><div class=\"label\">"
          << label << "</div></div>\n";
    };
    const std::string refImg = "<img data-role=\"ref\" alt=\"\">";
    const std::string testImg = "<img data-role=\"test\" alt=\"\">";
    pane("toggle", refImg + testImg, "<span id=\"lbl-toggle\"></span>");
    pane("swipe", refImg + "<div class=\"clip\">" + testImg + "</div><div class=\"divider\"></div>",
         "test &#8592; <input type=\"range\" id=\"swipe\" min=\"0\" max=\"100\" "
         "value=\"50\"> &#8594; reference");
    pane("ref", refImg, "reference");
    pane("test", testImg, "test");
    pane("heat", "<img data-role=\"heat\" alt=\"\">",
         "<span id=\"lbl-heat\"></span><img class=\"bar\" id=\"bar-heat\" alt=\"colour bar\">");
    // The FLIP pane's image is added by the script for layers that have one.
    pane("flip", "",
         "FLIP, 0 to 1" + (anyFlip
                               ? "<img class=\"bar\" alt=\"colour bar\" src=\"" + flipBar + "\">"
                               : std::string()));
    o << "</div>\n";

    // Where it fails: the regions and the worst pixels, each row a link into the viewer.
    const bool anyRegions = std::any_of(r.layers.begin(), r.layers.end(), [](const LayerStats& l) {
        return l.regions && !l.regions->top.empty();
    });
    if (anyRegions) {
        o << "<h2>Worst regions</h2>\n<table id=\"regions\"><tr><th>layer</th><th>box (x0,y0)"
          << "&#8211;(x1,y1)</th><th>pixels</th><th>worst |d|</th><th>at</th><th>ref</th>"
          << "<th>test</th><th>probe</th></tr>\n";
        for (const LayerStats& l : r.layers) {
            if (!l.regions) {
                continue;
            }
            for (const Region& g0 : l.regions->top) {
                o << "<tr class=\"go\" data-layer=\"" << xmlEscape(l.name) << "\" data-box=\""
                  << g0.x0 << "," << g0.y0 << "," << g0.x1 << "," << g0.y1 << "\"><td>"
                  << xmlEscape(l.name) << "</td><td>(" << g0.x0 << "," << g0.y0 << ")&#8211;("
                  << g0.x1 << "," << g0.y1 << ")</td><td>" << g0.pixels << "</td><td>"
                  << g(g0.worst.error) << "</td><td class=\"l\">(" << g0.worst.x << ","
                  << g0.worst.y << ") " << xmlEscape(g0.worst.channel) << "</td><td>"
                  << g(static_cast<double>(g0.worst.ref)) << "</td><td>"
                  << g(static_cast<double>(g0.worst.test)) << "</td><td class=\"l\"><code>"
                  << xmlEscape(probeCommand(r, g0.worst.x, g0.worst.y)) << "</code></td></tr>\n";
            }
        }
        o << "</table>\n";
    }
    if (!r.worst.empty()) {
        o << "<h2>Worst pixels</h2>\n<table id=\"worst\"><tr><th>#</th><th>at</th><th>layer"
          << "</th><th>channel</th><th>|d|</th><th>values (ref &#8594; test)</th></tr>\n";
        for (std::size_t i = 0; i < r.worst.size(); ++i) {
            const WorstPixel& w = r.worst[i];
            o << "<tr class=\"go\" data-layer=\"" << xmlEscape(w.layer) << "\" data-box=\"" << w.x
              << "," << w.y << "," << w.x << "," << w.y << "\"><td>" << i + 1 << "</td><td>(" << w.x
              << "," << w.y << ")</td><td class=\"l\">" << xmlEscape(w.layer)
              << "</td><td class=\"l\">" << xmlEscape(w.channel) << "</td><td>" << g(w.error)
              << "</td><td class=\"vals\">";
            for (const WorstValue& v : w.values) {
                o << xmlEscape(v.channel) << " " << g(static_cast<double>(v.ref)) << "&#8594;"
                  << g(static_cast<double>(v.test)) << " ";
            }
            o << "</td></tr>\n<tr><td></td><td colspan=\"5\" class=\"l\"><pre class=\"probe\">"
              << "<code>" << xmlEscape(w.probe) << "</code></pre></td></tr>\n";
        }
        o << "</table>\n";
    }

    // Every image once, as a data: URI; the viewer copies them into its panes. The page is
    // assembled in one string of its final size, each image's base64 written in place.
    o << "<div id=\"sandref-store\" hidden>\n";
    std::ostringstream tail;
    tail << "</div>\n<script type=\"application/json\" id=\"sandref-data\">" << json
         << "</script>\n<script>" << detail::kReportJs << "</script>\n</body>\n</html>\n";
    const auto bytesOf = [&](std::size_t i, std::size_t k) -> const std::string& {
        const std::string& png = pngs[i][k];
        return png.empty() ? zeroPng : png; // empty: the all-zero map
    };
    std::string page = o.str();
    const std::string t = tail.str();
    std::size_t size = page.size() + t.size();
    for (std::size_t i = 0; i < views.size(); ++i) {
        for (const auto& [role, k] : views[i].images) {
            size += 64 + role.size() + 4 * (bytesOf(i, k).size() + 2) / 3;
        }
    }
    page.reserve(size);
    for (std::size_t i = 0; i < views.size(); ++i) {
        for (const auto& [role, k] : views[i].images) {
            page += "<img id=\"img-" + std::to_string(i) + "-" + role +
                    "\" alt=\"\" src=\"data:image/png;base64,";
            appendBase64(page, bytesOf(i, k));
            page += "\">\n";
        }
    }
    page += t;
    return page;
}

std::string reportJunit(const Report& r) {
    std::size_t failures = 0;
    for (const LayerStats& l : r.layers) {
        failures += l.status == Status::Fail ? 1 : 0;
    }
    const std::string n = std::to_string(r.layers.size()), f = std::to_string(failures);
    std::ostringstream o;
    o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"sandref diff\" tests=\""
      << n << "\" failures=\"" << f << "\" errors=\"0\">\n  <testsuite name=\"sandref diff\" "
      << "tests=\"" << n << "\" failures=\"" << f << "\" errors=\"0\" skipped=\"0\">\n"
      << "    <properties>\n"
      << "      <property name=\"reference\" value=\"" << xmlEscape(r.ref) << "\"/>\n"
      << "      <property name=\"test\" value=\"" << xmlEscape(r.test) << "\"/>\n"
      << "      <property name=\"size\" value=\"" << r.width << "x" << r.height << "\"/>\n";
    if (!r.profile.empty()) {
        o << "      <property name=\"profile\" value=\"" << xmlEscape(r.profile) << "\"/>\n";
    }
    if (!r.rule.empty()) {
        o << "      <property name=\"rule\" value=\"" << xmlEscape(r.rule) << "\"/>\n";
    }
    o << "      <property name=\"status\" value=\"" << statusName(r.status) << "\"/>\n"
      << "    </properties>\n";
    for (const LayerStats& l : r.layers) {
        o << "    <testcase classname=\"sandref diff\" name=\"" << xmlEscape(l.name) << "\">\n";
        std::string summary = "values " + std::to_string(l.values) + ", mean|d| " + g(l.meanAbs) +
                              ", rmse " + g(l.rmse) + ", max|d| " + g(l.max.error);
        if (l.max.x >= 0) {
            summary += " at (" + std::to_string(l.max.x) + "," + std::to_string(l.max.y) + ") " +
                       l.max.channel;
        }
        summary +=
            ", failed " + std::to_string(l.failed) + " (" + percent(l.failed, l.values) + " %)";
        if (l.flip) {
            summary += ", FLIP mean " + g(l.flip->pooled.mean);
        }
        if (l.status == Status::Fail) {
            std::string message;
            for (const std::string& why : l.reasons) {
                message += (message.empty() ? "" : "; ") + why;
            }
            o << "      <failure message=\"" << xmlEscape(message) << "\" type=\"FAIL\">"
              << xmlEscape(summary);
            for (const std::string& why : l.reasons) {
                o << "\n" << xmlEscape(why);
            }
            o << "</failure>\n";
        }
        o << "      <system-out>" << xmlEscape(summary);
        for (const std::string& why : l.reasons) {
            if (l.status != Status::Fail) {
                o << "\nwarning: " << xmlEscape(why);
            }
        }
        for (const std::string& note : l.notes) {
            o << "\nnote: " << xmlEscape(note);
        }
        o << "</system-out>\n    </testcase>\n";
    }
    o << "  </testsuite>\n</testsuites>\n";
    return o.str();
}

} // namespace sandref::compare

// libFuzzer target for the scene reader: parseScene on the input text, with up to two --set
// overrides taken from the input's leading lines so the override code is fuzzed as well.
//
// Input layout: zero to two lines "--set path=value\n", then the scene text. A "--set" line
// that the command line would reject (no '=', or nothing before it) ends the override lines and
// stays part of the scene text, as does any third one.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "sandref/core/error.h"
#include "sandref/scene/scene_loader.h"

namespace {

constexpr std::string_view kSet = "--set ";
constexpr std::size_t kMaxOverrides = 2;

// Splits the leading override lines off `text` the way the CLI splits "--set path=value".
std::vector<sandref::Override> takeOverrides(std::string_view& text) {
    std::vector<sandref::Override> overrides;
    while (overrides.size() < kMaxOverrides && text.substr(0, kSet.size()) == kSet) {
        const std::size_t end = text.find('\n');
        const std::string_view line =
            text.substr(kSet.size(), end == std::string_view::npos ? end : end - kSet.size());
        const std::size_t eq = line.find('=');
        if (eq == std::string_view::npos || eq == 0) {
            break;
        }
        overrides.push_back(
            {std::string(line.substr(0, eq)), std::string(line.substr(eq + 1)), std::string()});
        text = end == std::string_view::npos ? std::string_view() : text.substr(end + 1);
    }
    return overrides;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    std::string_view text(reinterpret_cast<const char*>(data), size);
    const std::vector<sandref::Override> overrides = takeOverrides(text);
    try {
        const sandref::Scene scene = sandref::parseScene(std::string(text), "fuzz.json", overrides);
        static_cast<void>(scene);
    } catch (const sandref::InputError&) {
        // The documented answer to bad input; anything else escaping is a finding.
    } catch (const sandref::RenderError&) {
    }
    return 0;
}

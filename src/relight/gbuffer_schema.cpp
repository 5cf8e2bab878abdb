// The G-buffer channel schema (gbuffer_schema.h, docs/relight.md).
#include "sandref/relight/gbuffer_schema.h"

#include <algorithm>
#include <array>

namespace sandref::relight {

const std::vector<SchemaRow>& gbufferSchema() {
    static const std::vector<SchemaRow> rows{
        {{"P.X", "P.Y", "P.Z"},
         "world position, float32",
         "preferred when present (--position auto); --position stored requires it"},
        {{"windowDepth"},
         "depth in the --depth convention (window: d = 0.5 z_ndc + 0.5)",
         "without P.* or with --position reconstruct, unless --depth view"},
        {{"Z"}, "view depth in metres (sandref's Z)", "in place of windowDepth with --depth view"},
        {{"Nshade.X", "Nshade.Y", "Nshade.Z"},
         "shading normal (G1) in the --normal-encoding",
         "always (octahedral: X and Y hold u and v)"},
        {{"albedo.R", "albedo.G", "albedo.B"}, "linear albedo (G0.rgb)", "always"},
        {{"sandMask"}, "1 sand or snow, 0 other (G0.a)", "never (default: the material's)"},
        {{"roughness"}, "Oren-Nayar roughness (G2.r)", "when an Oren-Nayar diffuse runs"},
        {{"sparkleValue"}, "sampled sparkle value P (G2.b)", "when a sparkle layer runs"},
        {{"materialId"},
         "material index in scene order, -1 where nothing is drawn",
         "when the scene has more than one material"},
        {{"A"},
         "coverage: >= 0.5 where drawn",
         "one material, neither materialId nor a depth channel"},
    };
    return rows;
}

std::vector<std::string> schemaChannels() {
    std::vector<std::string> out;
    for (const SchemaRow& r : gbufferSchema()) {
        out.insert(out.end(), r.channels.begin(), r.channels.end());
    }
    return out;
}

bool isSchemaChannel(std::string_view name) {
    const std::vector<std::string> all = schemaChannels();
    return std::find(all.begin(), all.end(), name) != all.end();
}

std::string schemaTable() {
    std::vector<std::array<std::string, 3>> cells{{"channel", "content", "needed"}};
    for (const SchemaRow& r : gbufferSchema()) {
        std::string names;
        for (const std::string_view c : r.channels) {
            names += (names.empty() ? "" : ", ") + std::string(c);
        }
        cells.push_back({names, std::string(r.content), std::string(r.needed)});
    }
    std::array<std::size_t, 2> width{};
    for (const auto& c : cells) {
        width[0] = std::max(width[0], c[0].size());
        width[1] = std::max(width[1], c[1].size());
    }
    std::string out;
    for (const auto& c : cells) {
        out += "  " + c[0] + std::string(width[0] - c[0].size() + 2, ' ') + c[1] +
               std::string(width[1] - c[1].size() + 2, ' ') + c[2] + "\n";
    }
    return out;
}

} // namespace sandref::relight

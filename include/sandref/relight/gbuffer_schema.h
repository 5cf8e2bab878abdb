// The G-buffer channel schema of `sandref relight` and `sandref probe --gbuffer`: the one
// definition of the channels a stored G-buffer holds, what each is and when it is needed.
// The import checks --map keys against it and prints it with a missing-channel error;
// docs/relight.md holds the same table (the relight tests compare the two).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace sandref::relight {

struct SchemaRow {
    std::vector<std::string_view> channels; // our names (the keys of --map)
    std::string_view content;               // what the channels hold
    std::string_view needed;                // when relight reads them
};

[[nodiscard]] const std::vector<SchemaRow>& gbufferSchema();

// Every channel name of the schema, in table order.
[[nodiscard]] std::vector<std::string> schemaChannels();
[[nodiscard]] bool isSchemaChannel(std::string_view name);

// The schema as a plain-text table (one row per line, columns aligned, header first).
[[nodiscard]] std::string schemaTable();

} // namespace sandref::relight

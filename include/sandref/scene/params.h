// The scene parameters as a list: every key of the scene file with its type, default, range
// and description, from the one parameter table of the loader. `sandref params` prints it;
// the tables of docs/scene-format.md, section 4, are generated from it (tools/update-scene-docs).
#pragma once

#include <string>
#include <vector>

namespace sandref {

struct SceneParam {
    std::string path;         // JSON path: "materials.<name>.glint.exponent", "lights[i].color"
    std::string type;         // "number", "integer", "bool", "[r,g,b] linear", ...
    std::string defaultValue; // as the resolved scene writes it, or "required", "-" (none)
    std::string range;        // allowed values, including the float bounds
    std::string doc;          // one line
};

// One group of parameters: the top level, a light of one type, a material, a mesh, and the
// limits every number obeys (path = the limit's name, defaultValue = its value).
struct SceneParamGroup {
    std::string title;
    std::vector<SceneParam> params;
};

// Every parameter with its full path, nested objects expanded.
[[nodiscard]] std::vector<SceneParamGroup> sceneParams();

// One Markdown table of docs/scene-format.md: `name` is what its marker comments say
// (<!-- params:begin name --> ... <!-- params:end -->), `markdown` what lies between them.
struct SceneParamTable {
    std::string name;
    std::string markdown;
};

// The generated tables, in the order the document has them.
[[nodiscard]] std::vector<SceneParamTable> sceneParamTables();

} // namespace sandref

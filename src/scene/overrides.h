// --set path=value overrides, applied to the parsed document before validation
// (docs/scene-format.md, section 3).
#pragma once

#include "context.h"
#include "json_reader.h"
#include "sandref/scene/scene_loader.h"

namespace sandref::detail {

// Sets the value at ov.path in `root` (creating missing objects on the way) and records in
// `ctx` which paths the override set or created, so errors name the override. The value is read
// by readJson (a bare word that is not JSON is a string). Throws InputError ("--set ...") for a
// malformed path, a path through a non-object / non-array or past an array's end, a path deeper
// than kMaxJsonDepth, or a value that is JSON but bad (number out of range, duplicate key, too
// deep together with its path). Linear in the sizes of the path and the value.
void applyOverride(Json& root, const Override& ov, Context& ctx);

} // namespace sandref::detail

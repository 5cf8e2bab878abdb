#include "sandref/core/error.h"

namespace sandref {

std::string formatInputError(const std::string& file, int line, const std::string& where,
                             const std::string& what) {
    std::string s = file;
    if (line > 0) {
        s += ":" + std::to_string(line);
    }
    if (!where.empty()) {
        s += (s.empty() ? "" : ": ") + where;
    }
    s += (s.empty() ? "" : ": ") + what;
    return s;
}

} // namespace sandref

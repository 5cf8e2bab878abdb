// Hex SHA-256 of a byte string (Scene::sha256 is the digest of the scene file's bytes).
#pragma once

#include <string>
#include <string_view>

namespace sandref::detail {

// Lower-case hex digest; throws RenderError if OpenSSL fails.
[[nodiscard]] std::string sha256Hex(std::string_view bytes);

} // namespace sandref::detail

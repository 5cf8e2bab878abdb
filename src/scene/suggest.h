// "Did you mean" suggestions for unknown keys, enumeration values and material names.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace sandref::detail {

// Words longer than this get no suggestion, and candidates longer than this are never offered:
// every key and enumeration value is far shorter, and the comparison stays O(64 * 64).
inline constexpr std::size_t kMaxSuggestLength = 64;

// Optimal-string-alignment distance (Levenshtein plus adjacent transpositions), case-blind, or
// `limit + 1` when it is more than `limit` (also whenever the lengths differ by more than
// `limit`). One pass over three rows; both words at most kMaxSuggestLength long, or the
// answer is `limit + 1`.
[[nodiscard]] std::size_t editDistance(std::string_view a, std::string_view b, std::size_t limit);

// " (did you mean 'x'?)" for the first closest candidate within 1 + |word| / 4 steps; "" when
// there is none. Linear in the number of candidates, whatever the lengths.
[[nodiscard]] std::string suggestion(std::string_view word,
                                     const std::vector<std::string_view>& candidates);

} // namespace sandref::detail

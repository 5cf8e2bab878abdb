#include "suggest.h"

#include <algorithm>
#include <array>
#include <limits>

namespace sandref::detail {

namespace {

char lower(char c) {
    return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
}

} // namespace

std::size_t editDistance(std::string_view a, std::string_view b, std::size_t limit) {
    const std::size_t n = a.size(), m = b.size();
    const std::size_t over = limit + 1; // limit < SIZE_MAX in practice: callers pass small ones
    if (n > kMaxSuggestLength || m > kMaxSuggestLength || (n > m ? n - m : m - n) > limit) {
        return over;
    }
    // Rows i-2, i-1 and i of the (n+1) x (m+1) table.
    using Row = std::array<std::size_t, kMaxSuggestLength + 1>;
    Row r0{}, r1{}, r2{};
    Row* prev2 = &r0;
    Row* prev = &r1;
    Row* cur = &r2;
    for (std::size_t j = 0; j <= m; ++j) {
        (*prev)[j] = j;
    }
    for (std::size_t i = 1; i <= n; ++i) {
        (*cur)[0] = i;
        for (std::size_t j = 1; j <= m; ++j) {
            const std::size_t cost = lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1;
            std::size_t d = std::min({(*prev)[j] + 1, (*cur)[j - 1] + 1, (*prev)[j - 1] + cost});
            if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) &&
                lower(a[i - 2]) == lower(b[j - 1])) {
                d = std::min(d, (*prev2)[j - 2] + 1);
            }
            (*cur)[j] = d;
        }
        Row* const oldest = prev2;
        prev2 = prev;
        prev = cur;
        cur = oldest;
    }
    return std::min((*prev)[m], over);
}

std::string suggestion(std::string_view word, const std::vector<std::string_view>& candidates) {
    if (word.size() > kMaxSuggestLength) {
        return "";
    }
    const std::size_t allowed = 1 + word.size() / 4; // typos, not unrelated words
    std::size_t best = std::numeric_limits<std::size_t>::max();
    std::string_view bestName;
    for (const std::string_view c : candidates) {
        if (c.empty()) {
            continue;
        }
        const std::size_t dist = editDistance(word, c, allowed);
        if (dist <= allowed && dist < best) {
            best = dist;
            bestName = c;
        }
    }
    if (bestName.empty()) {
        return "";
    }
    return " (did you mean '" + std::string(bestName) + "'?)";
}

} // namespace sandref::detail

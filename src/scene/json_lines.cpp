#include "json_lines.h"

#include <cmath>
#include <cstdlib>
#include <unordered_set>

#include <nlohmann/json.hpp>

namespace sandref::detail {

std::string joinKey(const std::string& parent, std::string_view key) {
    std::string s = parent;
    if (!s.empty()) {
        s += '.';
    }
    s += key;
    return s;
}

std::string joinIndex(const std::string& parent, std::size_t index) {
    return parent + "[" + std::to_string(index) + "]";
}

namespace {

class Scanner {
public:
    explicit Scanner(std::string_view text) : text_(text) {}

    JsonLines run() {
        skipSpace();
        out_.lines[""] = line_;
        value("");
        return std::move(out_);
    }

private:
    [[nodiscard]] bool atEnd() const { return pos_ >= text_.size(); }
    [[nodiscard]] char peek() const { return atEnd() ? '\0' : text_[pos_]; }

    void advance() {
        if (text_[pos_] == '\n') {
            ++line_;
        }
        ++pos_;
    }

    // Whitespace and both comment forms, counting lines.
    void skipSpace() {
        while (!atEnd()) {
            const char c = peek();
            if (c == ' ' || c == '\t' || c == '\r' || c == '\n') {
                advance();
            } else if (c == '/' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '/') {
                while (!atEnd() && peek() != '\n') {
                    advance();
                }
            } else if (c == '/' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '*') {
                advance();
                advance();
                while (!atEnd() &&
                       !(peek() == '*' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '/')) {
                    advance();
                }
                if (!atEnd()) {
                    advance();
                    advance();
                }
            } else {
                return;
            }
        }
    }

    // A string literal starting at the opening quote; returns its decoded value.
    std::string stringLiteral() {
        const std::size_t start = pos_;
        advance(); // opening quote
        bool escaped = false;
        while (!atEnd() && peek() != '"') {
            if (peek() == '\\') {
                escaped = true;
                advance();
            }
            if (!atEnd()) {
                advance();
            }
        }
        if (!atEnd()) {
            advance(); // closing quote
        }
        const std::string_view raw = text_.substr(start, pos_ - start);
        if (!escaped) {
            return std::string(raw.substr(1, raw.size() - 2));
        }
        // Escapes (\n, \u00e9, surrogate pairs): let the real parser decode them identically.
        return nlohmann::json::parse(raw).get<std::string>();
    }

    void value(const std::string& path) {
        skipSpace();
        const char c = peek();
        if (c == '{') {
            object(path);
        } else if (c == '[') {
            array(path);
        } else if (c == '"') {
            (void)stringLiteral();
        } else {
            // Number or literal: runs up to the next delimiter.
            const std::size_t start = pos_;
            while (!atEnd()) {
                const char d = peek();
                if (d == ',' || d == ']' || d == '}' || d == ' ' || d == '\t' || d == '\r' ||
                    d == '\n' || d == '/') {
                    break;
                }
                advance();
            }
            const std::string token(text_.substr(start, pos_ - start));
            if (!token.empty() && (token[0] == '-' || (token[0] >= '0' && token[0] <= '9')) &&
                std::isinf(std::strtod(token.c_str(), nullptr)) && out_.overflowPath.empty()) {
                out_.overflowPath = path;
                out_.overflowToken = token;
                out_.overflowLine = line_;
            }
            if (pos_ == start && !atEnd() && c != ',' && c != ']' && c != '}') {
                advance(); // not JSON (only after a rejected parse): never stall
            }
        }
    }

    void object(const std::string& path) {
        advance(); // {
        std::unordered_set<std::string> seen;
        skipSpace();
        while (!atEnd() && peek() != '}') {
            const int keyLine = line_;
            const std::string key = stringLiteral();
            const std::string child = joinKey(path, key);
            if (!seen.insert(key).second && out_.duplicatePath.empty()) {
                out_.duplicatePath = child;
                out_.duplicateLine = keyLine;
            }
            out_.lines.emplace(child, keyLine);
            skipSpace();
            advance(); // :
            value(child);
            skipSpace();
            if (peek() == ',') {
                advance();
                skipSpace();
            }
        }
        if (!atEnd()) {
            advance(); // }
        }
    }

    void array(const std::string& path) {
        advance(); // [
        std::size_t index = 0;
        skipSpace();
        while (!atEnd() && peek() != ']') {
            const std::size_t before = pos_;
            const std::string child = joinIndex(path, index++);
            out_.lines.emplace(child, line_);
            value(child);
            if (pos_ == before) {
                advance(); // malformed input: keep moving
            }
            skipSpace();
            if (peek() == ',') {
                advance();
                skipSpace();
            }
        }
        if (!atEnd()) {
            advance(); // ]
        }
    }

    std::string_view text_;
    std::size_t pos_ = 0;
    int line_ = 1;
    JsonLines out_;
};

} // namespace

JsonLines scanJsonLines(std::string_view text) {
    return Scanner(text).run();
}

} // namespace sandref::detail

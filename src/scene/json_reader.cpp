#include "json_reader.h"

#include <algorithm>
#include <iterator>
#include <limits>
#include <memory>
#include <unordered_set>
#include <utility>

namespace sandref::detail {

std::string joinKey(const std::string& parent, std::string_view key) {
    std::string s;
    s.reserve(parent.size() + 1 + key.size());
    s = parent;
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

// Bytes the lexer has taken so far, with the line and column of the last one that is not
// whitespace. When the parser reports a value, the lexer has read exactly that value's last
// byte, or (after a number) one byte more, which is a delimiter on the same line or whitespace.
struct ReadPosition {
    std::size_t bytes = 0;
    std::size_t lineStart = 0; // offset of the first byte of the current line
    int line = 1;
    int lastLine = 1;
    int lastColumn = 1;
};

// A `const char*` that updates a ReadPosition as nlohmann's input adapter steps over it (the
// adapter keeps its own copy, so the counts live outside the iterator).
class CountingIterator {
public:
    using iterator_category = std::input_iterator_tag;
    using value_type = char;
    using difference_type = std::ptrdiff_t;
    using pointer = const char*;
    using reference = const char&;

    CountingIterator(const char* p, ReadPosition* pos) : p_(p), pos_(pos) {}
    reference operator*() const { return *p_; }
    CountingIterator& operator++() {
        const char c = *p_;
        if (c == '\n') {
            ++pos_->line;
            pos_->lineStart = pos_->bytes + 1;
        } else if (c != ' ' && c != '\t' && c != '\r') {
            pos_->lastLine = pos_->line;
            pos_->lastColumn = static_cast<int>(std::min<std::size_t>(
                pos_->bytes - pos_->lineStart + 1, std::numeric_limits<int>::max()));
        }
        ++pos_->bytes;
        ++p_;
        return *this;
    }
    CountingIterator operator++(int) {
        CountingIterator old = *this;
        ++*this;
        return old;
    }
    // C++20 derives != from ==, which is all the parser's input adapter compares with.
    friend bool operator==(const CountingIterator& a, const CountingIterator& b) {
        return a.p_ == b.p_;
    }

private:
    const char* p_;
    ReadPosition* pos_;
};

constexpr std::size_t kSmallObject = 16; // members compared one by one before hashing

} // namespace

// The SAX handler (a friend of SourceLines). Containers being filled are on frames_; the DOM is
// built in place: a child container is only ever appended while its parent is not growing, so
// pointers to open containers stay valid (as in nlohmann's own json_sax_dom_parser).
class JsonHandler {
public:
    using Kind = SourceLines::Kind;

    JsonHandler(JsonDocument& doc, const ReadPosition& pos, std::string_view text, int maxDepth)
        : root_(doc.root), lines_(doc.lines), pos_(pos), text_(text), maxDepth_(maxDepth) {}

    bool null() { return scalar(Json(nullptr)); }
    bool boolean(bool v) { return scalar(Json(v)); }
    bool number_integer(Json::number_integer_t v) { return scalar(Json(v)); }
    bool number_unsigned(Json::number_unsigned_t v) { return scalar(Json(v)); }
    bool number_float(Json::number_float_t v, const Json::string_t& /*asWritten*/) {
        return scalar(Json(v));
    }
    bool string(Json::string_t& v) { return scalar(Json(std::move(v))); }
    bool binary(Json::binary_t& /*unused*/) { return false; } // not produced by JSON text

    bool start_object(std::size_t /*unknown*/) { return open(Kind::Object); }
    bool start_array(std::size_t /*unknown*/) { return open(Kind::Array); }
    bool end_object() { return close(); }
    bool end_array() { return close(); }

    bool key(Json::string_t& k) {
        Frame& f = frames_[depth_ - 1];
        if (keys().size() + k.size() > std::numeric_limits<std::uint32_t>::max()) {
            return tooLarge();
        }
        SourceLines::Node n;
        n.line = static_cast<std::uint32_t>(pos_.lastLine);
        n.keyOffset = static_cast<std::uint32_t>(keys().size());
        n.keyLength = static_cast<std::uint32_t>(k.size());
        keys() += k;
        const auto id = static_cast<std::uint32_t>(nodes().size());
        nodes().push_back(n);
        if (isDuplicate(f, id)) {
            error_.kind = JsonError::Kind::DuplicateKey;
            error_.line = pos_.lastLine;
            error_.path = pathTo(id);
            failed_ = true;
            return false;
        }
        f.kids.push_back(id);
        if (f.set) {
            f.set->insert(id);
        }
        auto& members = f.value->get_ref<Json::object_t&>();
        members.emplace_back(std::move(k), Json()); // unique: checked above
        member_ = &members.back().second;
        memberNode_ = id;
        return true;
    }

    bool parse_error(std::size_t position, const std::string& lastToken,
                     const Json::exception& ex) {
        failed_ = true;
        if (ex.id == 406) { // out_of_range.406: a number beyond the double range
            error_.kind = JsonError::Kind::NumberOverflow;
            error_.line = pos_.lastLine;
            error_.path = pathOfPending();
            error_.what = lastToken;
            return false;
        }
        // ex.byte / position is the 1-based offset of the last byte the lexer read.
        const std::size_t end = std::min(position == 0 ? 0 : position - 1, text_.size());
        int line = 1;
        std::size_t lineStart = 0;
        for (std::size_t i = 0; i < end; ++i) {
            if (text_[i] == '\n') {
                ++line;
                lineStart = i + 1;
            }
        }
        error_.kind = JsonError::Kind::Syntax;
        error_.line = line;
        error_.column = static_cast<int>(
            std::min<std::size_t>(end - lineStart + 1, std::numeric_limits<int>::max()));
        std::string what = ex.what();
        const std::size_t cut = what.find(": ", what.find("parse error"));
        what = cut == std::string::npos ? what : what.substr(cut + 2);
        std::replace(what.begin(), what.end(), '\n', ' ');
        error_.what = std::move(what);
        return false;
    }

    [[nodiscard]] bool failed() const { return failed_; }
    [[nodiscard]] const JsonError& error() const { return error_; }

private:
    struct KeyHash {
        const JsonHandler* h;
        std::size_t operator()(std::uint32_t id) const {
            return std::hash<std::string_view>()(h->keyAt(id));
        }
    };
    struct KeyEqual {
        const JsonHandler* h;
        bool operator()(std::uint32_t a, std::uint32_t b) const {
            return h->keyAt(a) == h->keyAt(b);
        }
    };
    using KeySet = std::unordered_set<std::uint32_t, KeyHash, KeyEqual>;

    struct Frame {
        Json* value = nullptr;
        std::uint32_t node = 0;
        Kind kind = Kind::Object;
        std::vector<std::uint32_t> kids; // node ids of the members / elements so far
        std::unique_ptr<KeySet> set;     // objects past kSmallObject members
    };

    std::vector<SourceLines::Node>& nodes() { return lines_.nodes_; }
    std::string& keys() { return lines_.keys_; }
    [[nodiscard]] std::string_view keyAt(std::uint32_t id) const {
        return lines_.keyOf(lines_.nodes_[id]);
    }

    bool isDuplicate(Frame& f, std::uint32_t id) {
        if (!f.set && f.kids.size() < kSmallObject) {
            const std::string_view k = keyAt(id);
            return std::any_of(f.kids.begin(), f.kids.end(),
                               [&](std::uint32_t other) { return keyAt(other) == k; });
        }
        if (!f.set) {
            f.set = std::make_unique<KeySet>(f.kids.size() * 2, KeyHash{this}, KeyEqual{this});
            f.set->insert(f.kids.begin(), f.kids.end());
        }
        return f.set->count(id) != 0;
    }

    bool tooLarge() {
        // Only reachable past 4 GiB of keys or values; the scene loader stops at 16 MiB.
        failed_ = true;
        error_.kind = JsonError::Kind::Syntax;
        error_.line = pos_.lastLine;
        error_.column = pos_.lastColumn;
        error_.what = "document too large";
        return false;
    }

    // Puts a new value where the parser is: the top level, the pending object member, or the
    // next array element. Returns the value and its node id.
    std::pair<Json*, std::uint32_t> place(Json&& v, Kind kind) {
        if (depth_ == 0) {
            SourceLines::Node n;
            n.line = static_cast<std::uint32_t>(pos_.lastLine);
            n.kind = kind;
            nodes().push_back(n);
            root_ = std::move(v);
            return {&root_, 0};
        }
        Frame& f = frames_[depth_ - 1];
        if (f.kind == Kind::Object) {
            *member_ = std::move(v);
            nodes()[memberNode_].kind = kind;
            return {member_, memberNode_};
        }
        SourceLines::Node n;
        n.line = static_cast<std::uint32_t>(pos_.lastLine);
        n.kind = kind;
        const auto id = static_cast<std::uint32_t>(nodes().size());
        nodes().push_back(n);
        f.kids.push_back(id);
        auto& elements = f.value->get_ref<Json::array_t&>();
        elements.push_back(std::move(v));
        return {&elements.back(), id};
    }

    bool scalar(Json&& v) {
        if (nodes().size() >= std::numeric_limits<std::uint32_t>::max()) {
            return tooLarge();
        }
        (void)place(std::move(v), Kind::Scalar);
        return true;
    }

    bool open(Kind kind) {
        if (depth_ >= maxDepth_) {
            failed_ = true;
            error_.kind = JsonError::Kind::TooDeep;
            error_.line = pos_.lastLine;
            error_.column = pos_.lastColumn;
            error_.maxDepth = maxDepth_;
            return false;
        }
        if (nodes().size() >= std::numeric_limits<std::uint32_t>::max()) {
            return tooLarge();
        }
        const auto [value, id] =
            place(Json(kind == Kind::Object ? Json::value_t::object : Json::value_t::array), kind);
        if (static_cast<std::size_t>(depth_) == frames_.size()) {
            frames_.emplace_back();
        }
        Frame& f = frames_[static_cast<std::size_t>(depth_)];
        f.value = value;
        f.node = id;
        f.kind = kind;
        f.kids.clear();
        f.set.reset();
        ++depth_;
        return true;
    }

    bool close() {
        Frame& f = frames_[static_cast<std::size_t>(depth_ - 1)];
        SourceLines::Node& n = nodes()[f.node];
        n.first = static_cast<std::uint32_t>(lines_.children_.size());
        n.count = static_cast<std::uint32_t>(f.kids.size());
        lines_.children_.insert(lines_.children_.end(), f.kids.begin(), f.kids.end());
        f.set.reset();
        --depth_;
        return true;
    }

    // The dotted path of a node inside the open containers (a key just read, or an element).
    [[nodiscard]] std::string pathTo(std::uint32_t id) const {
        std::string path;
        for (int d = 1; d < depth_; ++d) {
            path = step(path, d - 1, frames_[static_cast<std::size_t>(d)].node);
        }
        return step(path, depth_ - 1, id);
    }

    // `parent` extended by the node `id`, a child of the open container at `frame`.
    [[nodiscard]] std::string step(const std::string& parent, int frame, std::uint32_t id) const {
        const Frame& f = frames_[static_cast<std::size_t>(frame)];
        if (f.kind == Kind::Object) {
            return joinKey(parent, keyAt(id));
        }
        // The element's index: its place among the container's children so far (or the next).
        const auto it = std::find(f.kids.begin(), f.kids.end(), id);
        return joinIndex(parent, static_cast<std::size_t>(it - f.kids.begin()));
    }

    // The path of the value being read when a number overflows.
    [[nodiscard]] std::string pathOfPending() const {
        if (depth_ == 0) {
            return "";
        }
        const Frame& top = frames_[static_cast<std::size_t>(depth_ - 1)];
        if (top.kind == Kind::Object) {
            return pathTo(memberNode_);
        }
        std::string path;
        for (int d = 1; d < depth_; ++d) {
            path = step(path, d - 1, frames_[static_cast<std::size_t>(d)].node);
        }
        return joinIndex(path, top.kids.size());
    }

    Json& root_;
    SourceLines& lines_;
    const ReadPosition& pos_;
    std::string_view text_;
    int maxDepth_;
    std::vector<Frame> frames_; // [0, depth_) are open; the rest are kept for their buffers
    int depth_ = 0;
    Json* member_ = nullptr; // the value slot of the key just read
    std::uint32_t memberNode_ = 0;
    bool failed_ = false;
    JsonError error_;
};

bool readJson(std::string_view text, JsonDocument& doc, JsonError& error, int maxDepth) {
    doc = JsonDocument();
    if (text.size() >= std::numeric_limits<std::uint32_t>::max()) {
        error = JsonError();
        error.line = 1;
        error.column = 1;
        error.what = "document too large";
        return false;
    }
    ReadPosition pos;
    JsonHandler handler(doc, pos, text, std::max(maxDepth, 0));
    const CountingIterator first(text.data(), &pos);
    const CountingIterator last(text.data() + text.size(), &pos);
    bool ok = false;
    try {
        ok = Json::sax_parse(first, last, &handler, Json::input_format_t::json,
                             /*strict=*/true, /*ignore_comments=*/true);
    } catch (const Json::exception& e) {
        // The parser reports through parse_error; anything thrown past it is still bad text.
        if (!handler.failed()) {
            error = JsonError();
            error.line = pos.lastLine;
            error.column = pos.lastColumn;
            error.what = e.what();
            doc = JsonDocument();
            return false;
        }
    }
    if (ok && !handler.failed()) {
        return true;
    }
    error = handler.error();
    if (!handler.failed()) { // sax_parse said no without telling why: should not happen
        error = JsonError();
        error.line = pos.lastLine;
        error.column = pos.lastColumn;
        error.what = "syntax error";
    }
    doc = JsonDocument(); // depth-limited, so destroying it is safe
    return false;
}

std::string describeJsonError(const JsonError& e, const std::string& fileName) {
    const std::string place = fileName + ":" + std::to_string(e.line) + ":";
    switch (e.kind) {
    case JsonError::Kind::TooDeep:
        return place + std::to_string(e.column) + ": nesting deeper than " +
               std::to_string(e.maxDepth) + " levels";
    case JsonError::Kind::NumberOverflow:
        return place + " " + (e.path.empty() ? "top level" : e.path) +
               ": number out of range: " + e.what;
    case JsonError::Kind::DuplicateKey: return place + " " + e.path + ": duplicate key";
    case JsonError::Kind::Syntax: break;
    }
    return place + std::to_string(e.column) + ": " + e.what;
}

int SourceLines::lineOf(std::string_view path) const {
    if (nodes_.empty()) {
        return 1;
    }
    const Node* n = &nodes_[0];
    std::size_t pos = 0;
    while (pos < path.size()) {
        const Node* next = nullptr;
        std::size_t after = pos;
        if (n->kind == Kind::Array && path[pos] == '[') {
            const std::size_t close = path.find(']', pos);
            if (close == std::string_view::npos || close == pos + 1) {
                break;
            }
            std::size_t index = 0;
            bool digits = true;
            for (std::size_t i = pos + 1; i < close && digits; ++i) {
                digits = path[i] >= '0' && path[i] <= '9' && index <= n->count;
                index = index * 10 + static_cast<std::size_t>(path[i] - '0');
            }
            if (!digits || index >= n->count) {
                break;
            }
            next = &nodes_[children_[n->first + index]];
            after = close + 1;
        } else if (n->kind == Kind::Object) {
            // The longest member key that the rest of the path starts with, followed by the
            // end, '.' or '[' (keys may themselves contain '.' or '[').
            const std::string_view rest = path.substr(pos);
            std::size_t best = 0;
            for (std::uint32_t c = 0; c < n->count; ++c) {
                const Node& child = nodes_[children_[n->first + c]];
                const std::string_view k = keyOf(child);
                if (rest.size() >= k.size() && rest.compare(0, k.size(), k) == 0 &&
                    (rest.size() == k.size() || rest[k.size()] == '.' || rest[k.size()] == '[') &&
                    (next == nullptr || k.size() > best)) {
                    next = &child;
                    best = k.size();
                }
            }
            after = pos + best;
        }
        if (next == nullptr) {
            break;
        }
        n = next;
        pos = after;
        if (pos < path.size() && path[pos] == '.') {
            ++pos;
        }
    }
    return static_cast<int>(n->line);
}

} // namespace sandref::detail

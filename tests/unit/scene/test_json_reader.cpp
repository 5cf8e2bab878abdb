// The scene loader's JSON reader and suggestion search (private headers of src/scene).
#include <catch2/catch.hpp>

#include <string>

#include "../../../src/scene/json_reader.h"
#include "../../../src/scene/suggest.h"

using namespace sandref::detail;

namespace {

struct Read {
    bool ok = false;
    JsonDocument doc;
    JsonError error;
    std::string message; // describeJsonError(), "" when ok
};

Read read(const std::string& text, int maxDepth = kMaxJsonDepth) {
    Read r;
    r.ok = readJson(text, r.doc, r.error, maxDepth);
    r.message = r.ok ? "" : describeJsonError(r.error, "t.json");
    return r;
}

} // namespace

TEST_CASE("readJson: builds the same document as nlohmann's parser", "[scene]") {
    const std::string text = R"({"b": [1, -2, 3.5, 18446744073709551615, "s\u00e9", true, null,
        {"x": {}}, []], "a": {"k": false}} // trailing comment)";
    const Read r = read(text);
    REQUIRE(r.ok);
    CHECK(r.doc.root == Json::parse(text, nullptr, true, true));
    CHECK(r.doc.root.dump() == Json::parse(text, nullptr, true, true).dump()); // order kept
    CHECK(r.doc.root["b"][1].is_number_integer());
    CHECK(r.doc.root["b"][3].is_number_unsigned());
    CHECK(read("  7 ").doc.root == 7);
}

TEST_CASE("readJson: records the line of every key and array element", "[scene]") {
    const std::string text = "// header\n"                // 1
                             "{\n"                        // 2
                             "  \"lights\": [\n"          // 3
                             "    { \"type\": 1,\n"       // 4
                             "      \"direction\": [0,\n" // 5
                             "        1e-3\n"             // 6: a number followed by a newline
                             "        , 2] },\n"          // 7
                             "    /* c */ 5\n"            // 8
                             "  ],\n"                     // 9
                             "  \"a.b\": { \"c\": 1 },\n" // 10: a key with a dot
                             "  \"a\": { \"b\": 2 }\n"    // 11
                             "}\n";
    const Read r = read(text);
    REQUIRE(r.ok);
    const SourceLines& l = r.doc.lines;
    CHECK(l.lineOf("") == 2);
    CHECK(l.lineOf("lights") == 3);
    CHECK(l.lineOf("lights[0]") == 4);
    CHECK(l.lineOf("lights[0].type") == 4);
    CHECK(l.lineOf("lights[0].direction") == 5);
    CHECK(l.lineOf("lights[0].direction[0]") == 5);
    CHECK(l.lineOf("lights[0].direction[1]") == 6);
    CHECK(l.lineOf("lights[0].direction[2]") == 7);
    CHECK(l.lineOf("lights[1]") == 8);
    // Paths the text does not spell out: the closest ancestor that it does.
    CHECK(l.lineOf("lights[0].color") == 4);
    CHECK(l.lineOf("lights[0].direction[7]") == 5);
    CHECK(l.lineOf("lights[x]") == 3);
    CHECK(l.lineOf("nothing.here") == 2);
    // Keys with '.' in them: the longest key that fits wins.
    CHECK(l.lineOf("a.b") == 10);
    CHECK(l.lineOf("a.b.c") == 10);
    CHECK(l.lineOf("a") == 11);
    CHECK(SourceLines().lineOf("x") == 1);
}

TEST_CASE("readJson: a key given twice is reported at the second one", "[scene]") {
    CHECK(read("{\"a\": 1,\n\"b\": {\"c\": 1,\n\"c\": 2}}").message ==
          "t.json:3: b.c: duplicate key");
    CHECK(read("[{}, {\"x\": [{\"k\": 0, \"k\": 0}]}]").message ==
          "t.json:1: [1].x[0].k: duplicate key");
    // Large objects switch to a hash set: still found, still in text order.
    std::string big = "{";
    for (int i = 0; i < 1000; ++i) {
        big += "\"k" + std::to_string(i) + "\": " + std::to_string(i) + ",\n";
    }
    CHECK(read(big + "\"end\": 0}").ok);
    CHECK(read(big + "\"k500\": 0}").message == "t.json:1001: k500: duplicate key");
    // The same key in different objects is fine.
    CHECK(read(R"({"a": {"k": 1}, "b": {"k": 1}, "k": [{"k": 1}, {"k": 2}]})").ok);
}

TEST_CASE("readJson: nesting beyond the limit is refused before it is built", "[scene]") {
    const auto nest = [](int n) {
        return std::string(static_cast<std::size_t>(n), '[') +
               std::string(static_cast<std::size_t>(n), ']');
    };
    CHECK(read(nest(kMaxJsonDepth)).ok);
    CHECK(read(nest(kMaxJsonDepth + 1)).message == "t.json:1:65: nesting deeper than 64 levels");
    CHECK(read(nest(3), 3).ok);
    CHECK(read(nest(4), 3).message == "t.json:1:4: nesting deeper than 3 levels");
    CHECK(read("{\"a\": {\"b\":\n  {}}}", 2).message == "t.json:2:3: nesting deeper than 2 levels");
    CHECK(read("1", 0).ok); // a scalar needs no level
    CHECK(read("[]", 0).message == "t.json:1:1: nesting deeper than 0 levels");
    // Far deeper than any stack: refused at level 65 (also when never closed).
    CHECK(read(nest(1000000)).message == "t.json:1:65: nesting deeper than 64 levels");
    CHECK(read(std::string(1000000, '[')).message == "t.json:1:65: nesting deeper than 64 levels");
}

TEST_CASE("readJson: syntax errors and overflowing numbers give their place", "[scene]") {
    CHECK(read("{\n  \"a\": 1\n  \"b\": 2 }").message ==
          "t.json:3:5: syntax error while parsing object - unexpected string literal; "
          "expected '}'");
    CHECK(read("").message.rfind("t.json:1:1: syntax error", 0) == 0);
    CHECK(read("{} x").message.rfind("t.json:1:4: syntax error", 0) == 0);
    CHECK(read("\"\xff\"")
              .message.rfind("t.json:1:2: syntax error while parsing value - "
                             "invalid string: ill-formed UTF-8 byte",
                             0) == 0);
    const Read o = read("{\"a\": [1,\n 1e400 \"broken");
    REQUIRE(o.error.kind == JsonError::Kind::NumberOverflow);
    CHECK(o.error.path == "a[1]");
    CHECK(o.message == "t.json:2: a[1]: number out of range: 1e400");
    CHECK(read("{\"a\": {\"b\": -1e999}}").message == "t.json:1: a.b: number out of range: -1e999");
    CHECK(read("[[], [0, 1e999]]").message == "t.json:1: [1][1]: number out of range: 1e999");
    CHECK(read("1e999").message == "t.json:1: top level: number out of range: 1e999");
    // A document that failed is left empty.
    CHECK(o.doc.root.is_null());
}

TEST_CASE("readJson: wide documents stay linear", "[scene]") {
    std::string text = "[";
    for (int i = 0; i < 200000; ++i) {
        text += i == 0 ? "\n0" : ",\n0";
    }
    text += "]";
    const Read r = read(text);
    REQUIRE(r.ok);
    CHECK(r.doc.root.size() == 200000u);
    CHECK(r.doc.lines.lineOf("[199999]") == 200001);
}

TEST_CASE("editDistance and suggestion: bounded in length and distance", "[scene]") {
    CHECK(editDistance("exponnet", "exponent", 3) == 1); // one transposition
    CHECK(editDistance("Bilinar", "bilinear", 3) == 1);  // case-blind
    CHECK(editDistance("", "abc", 3) == 3);
    CHECK(editDistance("abc", "", 2) == 3);      // over the limit: limit + 1
    CHECK(editDistance("abcdef", "ab", 3) == 4); // lengths differ by more than the limit
    CHECK(editDistance("kitten", "sitting", 5) == 3);
    const std::string huge(100000, 'a');
    CHECK(editDistance(huge, huge, 10) == 11); // longer than kMaxSuggestLength: not compared
    CHECK(suggestion("exponnet", {"enabled", "exponent", "strength"}) ==
          " (did you mean 'exponent'?)");
    CHECK(suggestion("colour", {"color", "colors"}) == " (did you mean 'color'?)"); // first best
    CHECK(suggestion("zzz", {"enabled", "exponent"}).empty());
    CHECK(suggestion(huge, {"a", huge}).empty());
    CHECK(suggestion("a", {"", "b"}) == " (did you mean 'b'?)");
}

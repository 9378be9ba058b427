#include "decant/core/json.hpp"

#include "decant/core/error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace decant {
namespace {

std::string jsonLiteral(std::string_view text) {
  std::string out;
  appendJsonString(out, text);
  return out;
}

std::string number(double value) {
  std::string out;
  appendJsonNumber(out, value);
  return out;
}

// The message parseJson gives for `text` ("" if it parses).
std::string refusal(std::string_view text) {
  try {
    parseJson(text);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Json, StringsEscapeQuotesBackslashesAndEveryControlCharacter) {
  EXPECT_EQ(jsonLiteral("plain"), "\"plain\"");
  EXPECT_EQ(jsonLiteral("say \"hi\" \\ now"), "\"say \\\"hi\\\" \\\\ now\"");
  EXPECT_EQ(jsonLiteral("\n\r\t\b\f"), "\"\\n\\r\\t\\b\\f\"");
  EXPECT_EQ(jsonLiteral(std::string("\x01\x1f", 2)), "\"\\u0001\\u001f\"");
  EXPECT_EQ(jsonLiteral("caf\xc3\xa9"), "\"caf\xc3\xa9\"");  // UTF-8 passes through
  for (const std::string& text : {std::string(), std::string("a\"b"), std::string("tab\there"), std::string("\x00z", 2),
                                  std::string("\xe2\x82\xac")})
    EXPECT_EQ(parseJson(jsonLiteral(text)).text, text);
}

TEST(Json, NumbersAreShortestAndReadBackBitForBit) {
  EXPECT_EQ(number(0.1), "0.1");
  EXPECT_EQ(number(-2.0), "-2");
  EXPECT_EQ(number(1e-300), "1e-300");
  for (double v : {0.1, 1.0 / 3.0, 0.30000000000000004, -123456.789e10, std::numeric_limits<double>::denorm_min(),
                   std::numeric_limits<double>::max()}) {
    const JsonValue read = parseJson(number(v));
    ASSERT_EQ(read.kind, JsonValue::Kind::Number);
    EXPECT_EQ(read.number, v) << number(v);
  }
}

TEST(Json, NonFiniteNumbersAreRefusedOrWrittenAsNull) {
  std::string out;
  try {
    appendJsonNumber(out, std::nan(""));
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "value");
  }
  appendJsonNumberOrNull(out, std::numeric_limits<double>::infinity());
  out += ',';
  appendJsonNumberOrNull(out, 2.5);
  EXPECT_EQ(out, "null,2.5");
}

TEST(Json, ParsesNestedDocumentsInOrder) {
  const JsonValue v = parseJson(R"( {"b": [1, true, null, "x"], "a": {"c": -0.5e1}} )");
  ASSERT_EQ(v.kind, JsonValue::Kind::Object);
  ASSERT_EQ(v.fields.size(), 2u);
  EXPECT_EQ(v.fields[0].first, "b");  // document order
  const JsonValue* b = v.find("b");
  ASSERT_NE(b, nullptr);
  ASSERT_EQ(b->items.size(), 4u);
  EXPECT_EQ(b->items[0].number, 1.0);
  EXPECT_TRUE(b->items[1].boolean);
  EXPECT_EQ(b->items[2].kind, JsonValue::Kind::Null);
  EXPECT_EQ(b->items[3].text, "x");
  EXPECT_EQ(v.find("a")->find("c")->number, -5.0);
  EXPECT_EQ(v.find("missing"), nullptr);
  EXPECT_EQ(parseJson(R"("\u00e9\ud83d\ude00")").text, "\xc3\xa9\xf0\x9f\x98\x80");
}

TEST(Json, MalformedDocumentsAreRefusedWithTheColumn) {
  EXPECT_EQ(refusal("[1, 2]"), "");
  EXPECT_EQ(refusal("[1, 2,]"), "column 7: expected a value");
  EXPECT_EQ(refusal("{\"a\": 1, \"a\": 2}"), "column 13: duplicate field \"a\"");
  EXPECT_NE(refusal("\"tab\there\"").find("control character in a string"), std::string::npos);
  EXPECT_NE(refusal("[1] 2").find("unexpected text after the value"), std::string::npos);
  EXPECT_NE(refusal("01").find("column"), std::string::npos);
  EXPECT_NE(refusal("\"\\ud83d\"").find("unpaired surrogate"), std::string::npos);
  EXPECT_NE(refusal("1e999").find("out of the range"), std::string::npos);
  // Hostile nesting is refused before it can exhaust the stack.
  EXPECT_NE(refusal(std::string(100000, '[')).find("nested deeper than 64"), std::string::npos);
  EXPECT_EQ(refusal(std::string(64, '[') + std::string(64, ']')), "");
}

TEST(Json, TypedFieldsAndNumberArraysNameWhatIsWrong) {
  const JsonValue o = parseJson(R"({"a":1.5,"s":"x","v":[1,2,3],"w":[1,"two"]})");
  EXPECT_DOUBLE_EQ(jsonField(o, "a", JsonValue::Kind::Number)->number, 1.5);
  EXPECT_EQ(jsonField(o, "missing", JsonValue::Kind::Number, false), nullptr);
  const auto message = [](auto&& call) {
    try {
      call();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message([&] { jsonField(o, "missing", JsonValue::Kind::Number); }), "field 'missing' is missing");
  EXPECT_EQ(message([&] { jsonField(o, "s", JsonValue::Kind::Number); }), "field 's' must be a number, not a string");
  EXPECT_EQ(jsonNumbers(*o.find("v"), "v"), (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(jsonNumbers(*o.find("v"), "v", 3).size(), 3u);
  EXPECT_EQ(message([&] { jsonNumbers(*o.find("v"), "v", 2); }), "field 'v' must be an array of 2");
  EXPECT_EQ(message([&] { jsonNumbers(*o.find("a"), "a"); }), "field 'a' must be an array");
  EXPECT_EQ(message([&] { jsonNumbers(*o.find("w"), "w"); }), "field 'w[1]' must be a number");
}

TEST(Json, KindNamesReadInMessages) {
  EXPECT_STREQ(jsonKindName(JsonValue::Kind::String), "a string");
  EXPECT_STREQ(jsonKindName(JsonValue::Kind::Array), "an array");
}

}  // namespace
}  // namespace decant

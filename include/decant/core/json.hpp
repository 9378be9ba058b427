#pragma once
// Just enough JSON for decant's own documents: the experience store's JSON lines, the learners'
// persisted state and the skills' traces. Numbers are written in the shortest form that reads back
// to the same double (std::to_chars), so vectors round-trip bit for bit; reading is strict RFC 8259.

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace decant {

/// Appends value as a JSON string literal (quoted, escaped) to out.
void appendJsonString(std::string& out, std::string_view value);
/// Appends a finite double in its shortest exact form to out; throws InvalidArgument("value") for
/// NaN and infinities, which JSON cannot express.
void appendJsonNumber(std::string& out, double value);
/// Appends value as appendJsonNumber does, or null when it is NaN or infinite.
void appendJsonNumberOrNull(std::string& out, double value);

/// One member of a JSON object (below).
struct JsonField;

/// A parsed JSON value.
struct JsonValue {
  /// The JSON types.
  enum class Kind { Null, Bool, Number, String, Array, Object };
  Kind kind = Kind::Null;                                ///< Which of them this value is.
  bool boolean = false;                                  ///< For Bool.
  double number = 0.0;                                   ///< For Number.
  std::string text;                                      ///< For String.
  std::vector<JsonValue> items;                          ///< For Array.
  std::vector<JsonField> fields;                         ///< For Object, in document order.

  /// The field named key of an object, or nullptr (the parser refuses repeated names).
  const JsonValue* find(std::string_view key) const;
};

/// One member of a JSON object. A named struct rather than std::pair<std::string, JsonValue>:
/// the pair of a still-incomplete JsonValue is refused by clang with libstdc++ 12.
struct JsonField {
  /// A member called `name` holding `value`.
  JsonField(std::string name, JsonValue value) : first(std::move(name)), second(std::move(value)) {}
  std::string first;  ///< The member's name.
  JsonValue second;   ///< Its value.
};

/// Name of a kind for messages ("a string", "an array", ...).
const char* jsonKindName(JsonValue::Kind kind);

/// Parses one complete JSON document; throws decant::Error("column N: ...") when malformed.
JsonValue parseJson(std::string_view text);

/// The member `key` of `object` checked to be of `kind`: nullptr when it is absent and not
/// required; throws Error("field 'KEY' is missing" or "field 'KEY' must be a number, not a string").
const JsonValue* jsonField(const JsonValue& object, std::string_view key, JsonValue::Kind kind, bool required = true);
/// The numbers of the array `value`, called `name` in messages: throws Error("field 'NAME' must be
/// an array of N" when `size` (N >= 0) does not match, "field 'NAME[i]' must be a number").
std::vector<double> jsonNumbers(const JsonValue& value, const std::string& name, long size = -1);

}  // namespace decant

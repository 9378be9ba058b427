#include "decant/core/json.hpp"

#include "decant/core/error.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <system_error>

namespace decant {

namespace {

/// Nesting depth at most, so hostile input cannot overflow the stack.
constexpr int kMaxDepth = 64;
/// Enough characters for any double in shortest form.
constexpr std::size_t kNumberBuffer = 32;

constexpr char kHexDigits[] = "0123456789abcdef";

void appendUtf8(std::string& out, std::uint32_t code) {
  if (code < 0x80) {
    out += static_cast<char>(code);
  } else if (code < 0x800) {
    out += static_cast<char>(0xC0 | (code >> 6));
    out += static_cast<char>(0x80 | (code & 0x3F));
  } else if (code < 0x10000) {
    out += static_cast<char>(0xE0 | (code >> 12));
    out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (code & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (code >> 18));
    out += static_cast<char>(0x80 | ((code >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (code & 0x3F));
  }
}

/// Recursive-descent reader over one document.
class Parser {
public:
  explicit Parser(std::string_view text) : text_(text) {}

  JsonValue document() {
    JsonValue value = parseValue(0);
    skipSpace();
    if (pos_ != text_.size()) fail("unexpected text after the value");
    return value;
  }

private:
  [[noreturn]] void fail(const std::string& what) const {
    throw Error("column " + std::to_string(pos_ + 1) + ": " + what);
  }
  void skipSpace() {
    while (pos_ < text_.size() &&
           (text_[pos_] == ' ' || text_[pos_] == '\t' || text_[pos_] == '\n' || text_[pos_] == '\r'))
      ++pos_;
  }
  bool consume(char c) {
    if (pos_ < text_.size() && text_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  void expect(char c) {
    if (!consume(c)) fail(std::string("expected '") + c + "'");
  }
  void literal(std::string_view word) {
    if (text_.substr(pos_, word.size()) != word) fail("unknown literal");
    pos_ += word.size();
  }

  JsonValue parseValue(int depth) {
    if (depth > kMaxDepth) fail("nested deeper than " + std::to_string(kMaxDepth));
    skipSpace();
    if (pos_ >= text_.size()) fail("unexpected end of line");
    JsonValue value;
    const char c = text_[pos_];
    if (c == '{') {
      value.kind = JsonValue::Kind::Object;
      ++pos_;
      skipSpace();
      if (consume('}')) return value;
      do {
        skipSpace();
        if (pos_ >= text_.size() || text_[pos_] != '"') fail("expected a field name");
        std::string key = parseString();
        for (const auto& field : value.fields)
          if (field.first == key) fail("duplicate field \"" + key + "\"");
        skipSpace();
        expect(':');
        value.fields.emplace_back(std::move(key), parseValue(depth + 1));
        skipSpace();
      } while (consume(','));
      expect('}');
    } else if (c == '[') {
      value.kind = JsonValue::Kind::Array;
      ++pos_;
      skipSpace();
      if (consume(']')) return value;
      do {
        value.items.push_back(parseValue(depth + 1));
        skipSpace();
      } while (consume(','));
      expect(']');
    } else if (c == '"') {
      value.kind = JsonValue::Kind::String;
      value.text = parseString();
    } else if (c == 't') {
      literal("true");
      value.kind = JsonValue::Kind::Bool;
      value.boolean = true;
    } else if (c == 'f') {
      literal("false");
      value.kind = JsonValue::Kind::Bool;
    } else if (c == 'n') {
      literal("null");
    } else {
      value.kind = JsonValue::Kind::Number;
      value.number = parseNumber();
    }
    return value;
  }

  // RFC 8259 number grammar, checked here because from_chars also accepts "inf", "nan" and hex.
  double parseNumber() {
    const std::size_t start = pos_;
    const auto digits = [&] {
      const std::size_t first = pos_;
      while (pos_ < text_.size() && text_[pos_] >= '0' && text_[pos_] <= '9') ++pos_;
      return pos_ - first;
    };
    consume('-');
    if (consume('0')) {
    } else if (digits() == 0) {
      fail("expected a value");
    }
    if (consume('.') && digits() == 0) fail("expected digits after '.'");
    if (consume('e') || consume('E')) {
      if (!consume('+')) consume('-');
      if (digits() == 0) fail("expected digits in the exponent");
    }
    double number = 0.0;
    const auto [end, error] = std::from_chars(text_.data() + start, text_.data() + pos_, number);
    if (error == std::errc::result_out_of_range) {
      pos_ = start;
      fail("number out of the range of a double");
    }
    if (error != std::errc() || end != text_.data() + pos_) {
      pos_ = start;
      fail("malformed number");
    }
    return number;
  }

  std::uint32_t parseHex4() {
    if (pos_ + 4 > text_.size()) fail("truncated \\u escape");
    std::uint32_t code = 0;
    for (int i = 0; i < 4; ++i) {
      const char h = text_[pos_++];
      code <<= 4;
      if (h >= '0' && h <= '9') code |= static_cast<std::uint32_t>(h - '0');
      else if (h >= 'a' && h <= 'f') code |= static_cast<std::uint32_t>(h - 'a' + 10);
      else if (h >= 'A' && h <= 'F') code |= static_cast<std::uint32_t>(h - 'A' + 10);
      else fail("bad hex digit in \\u escape");
    }
    return code;
  }

  std::string parseString() {
    expect('"');
    std::string out;
    while (true) {
      if (pos_ >= text_.size()) fail("unterminated string");
      const char c = text_[pos_++];
      if (c == '"') return out;
      if (static_cast<unsigned char>(c) < 0x20) fail("control character in a string");
      if (c != '\\') {
        out += c;
        continue;
      }
      if (pos_ >= text_.size()) fail("unterminated escape");
      const char e = text_[pos_++];
      switch (e) {
        case '"': out += '"'; break;
        case '\\': out += '\\'; break;
        case '/': out += '/'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'n': out += '\n'; break;
        case 'r': out += '\r'; break;
        case 't': out += '\t'; break;
        case 'u': {
          std::uint32_t code = parseHex4();
          if (code >= 0xD800 && code <= 0xDBFF) {
            if (!consume('\\') || !consume('u')) fail("unpaired surrogate in \\u escape");
            const std::uint32_t low = parseHex4();
            if (low < 0xDC00 || low > 0xDFFF) fail("unpaired surrogate in \\u escape");
            code = 0x10000 + ((code - 0xD800) << 10) + (low - 0xDC00);
          } else if (code >= 0xDC00 && code <= 0xDFFF) {
            fail("unpaired surrogate in \\u escape");
          }
          appendUtf8(out, code);
          break;
        }
        default: fail(std::string("unknown escape '\\") + e + "'");
      }
    }
  }

  std::string_view text_;
  std::size_t pos_ = 0;
};

}  // namespace

void appendJsonString(std::string& out, std::string_view value) {
  out += '"';
  for (const char c : value) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      case '\b': out += "\\b"; break;
      case '\f': out += "\\f"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          out += "\\u00";
          out += kHexDigits[(c >> 4) & 0xF];
          out += kHexDigits[c & 0xF];
        } else {
          out += c;
        }
    }
  }
  out += '"';
}

void appendJsonNumber(std::string& out, double value) {
  if (!std::isfinite(value)) throw InvalidArgument("value", "JSON has no non-finite numbers");
  char buffer[kNumberBuffer];
  const auto [end, error] = std::to_chars(buffer, buffer + kNumberBuffer, value);
  if (error != std::errc()) throw Error("appendJsonNumber: to_chars failed");
  out.append(buffer, end);
}

void appendJsonNumberOrNull(std::string& out, double value) {
  if (std::isfinite(value)) appendJsonNumber(out, value);
  else out += "null";
}

const JsonValue* JsonValue::find(std::string_view key) const {
  const JsonValue* found = nullptr;
  for (const auto& [name, value] : fields)
    if (name == key) found = &value;
  return found;
}

const JsonValue* jsonField(const JsonValue& object, std::string_view key, JsonValue::Kind kind, bool required) {
  const JsonValue* value = object.find(key);
  const std::string name(key);
  if (value == nullptr) {
    if (required) throw Error("field '" + name + "' is missing");
    return nullptr;
  }
  if (value->kind != kind)
    throw Error("field '" + name + "' must be " + jsonKindName(kind) + ", not " + jsonKindName(value->kind));
  return value;
}

std::vector<double> jsonNumbers(const JsonValue& value, const std::string& name, long size) {
  if (value.kind != JsonValue::Kind::Array || (size >= 0 && value.items.size() != static_cast<std::size_t>(size)))
    throw Error("field '" + name + "' must be an array" + (size >= 0 ? " of " + std::to_string(size) : std::string()));
  std::vector<double> out;
  out.reserve(value.items.size());
  for (std::size_t i = 0; i < value.items.size(); ++i) {
    if (value.items[i].kind != JsonValue::Kind::Number)
      throw Error("field '" + name + "[" + std::to_string(i) + "]' must be a number");
    out.push_back(value.items[i].number);
  }
  return out;
}

const char* jsonKindName(JsonValue::Kind kind) {
  switch (kind) {
    case JsonValue::Kind::Null: return "null";
    case JsonValue::Kind::Bool: return "a boolean";
    case JsonValue::Kind::Number: return "a number";
    case JsonValue::Kind::String: return "a string";
    case JsonValue::Kind::Array: return "an array";
    case JsonValue::Kind::Object: return "an object";
  }
  return "?";
}

JsonValue parseJson(std::string_view text) { return Parser(text).document(); }

}  // namespace decant

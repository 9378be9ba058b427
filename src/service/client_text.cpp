#include "decant/service/client_text.hpp"

#include <algorithm>

namespace decant {

std::string printableText(const std::string& text) {
  static const char* const kHex = "0123456789abcdef";
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte >= 0x20 && byte < 0x7f) {
      out += c;
    } else {
      out += "\\x";
      out += kHex[byte >> 4];
      out += kHex[byte & 0xf];
    }
  }
  return out;
}

std::string quotedText(const std::string& text) {
  if (text.size() <= kMaxQuotedBytes) return printableText(text);
  return printableText(text.substr(0, kMaxQuotedBytes)) + "... (" + std::to_string(text.size()) + " bytes)";
}

std::string boundedMessage(const std::string& message, std::size_t max_bytes) {
  max_bytes = std::max<std::size_t>(max_bytes, 16);
  if (message.size() <= max_bytes) return message;
  return message.substr(0, max_bytes - 3) + "...";
}

}  // namespace decant

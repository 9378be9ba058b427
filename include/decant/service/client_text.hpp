#pragma once
// Client text in the service's refusals (issue 21 §2): a refusal quotes at most a short, escaped
// prefix of what the client sent, and no status message exceeds kMaxStatusMessageBytes, so every
// refusal fits gRPC's default metadata limit (8 KB) and reaches the client as sent.

#include <cstddef>
#include <string>

namespace decant {

/// The most bytes of client text a refusal quotes (before escaping).
constexpr std::size_t kMaxQuotedBytes = 64;
/// The longest status message the service sends [bytes].
constexpr std::size_t kMaxStatusMessageBytes = 1024;

/// Client text made safe for an error message: bytes outside printable ASCII become \xNN, so that
/// a NUL cannot cut a message short (what() is a C string) nor an escape sequence garble a log.
std::string printableText(const std::string& text);
/// printableText() of at most kMaxQuotedBytes of `text`, followed by "... (N bytes)" when cut.
std::string quotedText(const std::string& text);
/// `message` cut to at most `max_bytes` (at least 16), ending in "..." when cut.
std::string boundedMessage(const std::string& message, std::size_t max_bytes = kMaxStatusMessageBytes);

}  // namespace decant

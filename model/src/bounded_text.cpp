#include "rispa/config/bounded_text.hpp"

namespace rispa::config {

std::string bounded(std::string_view text, std::size_t max_bytes) {
  const bool cut = text.size() > max_bytes;
  std::size_t end = cut ? max_bytes : text.size();
  // Never split a multi-byte character: back up over continuation bytes (10xxxxxx).
  while (cut && end > 0 && (static_cast<unsigned char>(text[end]) & 0xC0U) == 0x80U) --end;
  std::string out;
  out.reserve(end + 3);
  for (const char c : text.substr(0, end)) {
    const auto byte = static_cast<unsigned char>(c);
    out += byte < 0x20U || byte == 0x7FU ? '?' : c;
  }
  if (cut) out += "\u2026";
  return out;
}

}  // namespace rispa::config

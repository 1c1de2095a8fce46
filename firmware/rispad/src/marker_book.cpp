#include "rispa/daemon/marker_book.hpp"

#include <stdexcept>

namespace rispa::daemon {

std::string marker_text(const std::string& text) {
  if (text.size() > kMaxMarkerBytes) {
    throw std::invalid_argument("a marker holds at most " + std::to_string(kMaxMarkerBytes) + " bytes");
  }
  std::string clean = text;
  for (char& c : clean) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte == 0x7F || c == ',' || c == '"') c = ' ';
  }
  const auto first = clean.find_first_not_of(' ');
  if (first == std::string::npos) throw std::invalid_argument("a marker needs some text");
  return clean.substr(first, clean.find_last_not_of(' ') - first + 1);
}

std::optional<uint64_t> MarkerBook::add(std::string text) {
  const std::lock_guard lock(mutex_);
  if (texts_.size() >= kMaxPending) return std::nullopt;
  const uint64_t sequence = next_++;
  texts_.emplace(sequence, std::move(text));
  return sequence;
}

std::string MarkerBook::take(uint64_t after, uint64_t upto) {
  const std::lock_guard lock(mutex_);
  std::string joined;
  for (auto it = texts_.upper_bound(after); it != texts_.end() && it->first <= upto;) {
    joined += (joined.empty() ? "" : "; ") + it->second;
    it = texts_.erase(it);
  }
  return joined;
}

}  // namespace rispa::daemon

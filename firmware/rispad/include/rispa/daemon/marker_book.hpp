#pragma once
// `rispactl mark "text"`: the text stays off the control thread. The command side stores it here and
// posts only its sequence number through the mailbox; the control thread copies that number into each
// telemetry record; the telemetry writer looks the texts up when the number grows and prints them in
// the `marker` column of that record.

#include <cstddef>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>

namespace rispa::daemon {

// At most this many bytes of marker text; longer texts are refused.
inline constexpr std::size_t kMaxMarkerBytes = 120;

// The text as the CSV column holds it: control characters (newlines, tabs), commas and double quotes
// become spaces, leading and trailing spaces go. Throws std::invalid_argument (a message for the
// operator) when it is empty afterwards or longer than kMaxMarkerBytes.
std::string marker_text(const std::string& text);

class MarkerBook {
 public:
  // Stores `text` (already marker_text()) and returns its sequence number (1, 2, ...); empty when
  // kMaxPending texts wait for the writer already.
  std::optional<uint64_t> add(std::string text);
  // The texts of markers after `after` up to `upto`, joined by "; ", forgotten here.
  std::string take(uint64_t after, uint64_t upto);

  static constexpr std::size_t kMaxPending = 1024;

 private:
  std::mutex mutex_;
  std::map<uint64_t, std::string> texts_;
  uint64_t next_ = 1;
};

}  // namespace rispa::daemon

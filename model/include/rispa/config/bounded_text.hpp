#pragma once
// Names a user chose (keys, file paths, command names) are quoted in error messages cut to a bounded
// length: an error reply never grows with its input and a control character cannot start a new log line.

#include <cstddef>
#include <string>
#include <string_view>

namespace rispa::config {

inline constexpr std::size_t kMaxQuotedBytes = 64;       // keys, names, values
inline constexpr std::size_t kMaxQuotedPathBytes = 160;  // file paths

// At most `max_bytes` of `text` (cut at a UTF-8 character boundary, then "…"), control characters
// shown as '?'.
[[nodiscard]] std::string bounded(std::string_view text, std::size_t max_bytes = kMaxQuotedBytes);

}  // namespace rispa::config

#pragma once
// Who may do what on rispa-web: pure functions of the request's peer, Host header and token.
//   - a control action (POST) needs the token in the X-Rispa-Token header: a cross-site form or
//     image cannot set a header, and a cross-origin script cannot without a CORS preflight that
//     rispa-web never answers;
//   - the read-only view needs no token only from a loopback peer naming a loopback host (the Host
//     check keeps a web page that rebinds its DNS name to 127.0.0.1 from reading it).

#include <string>

namespace rispa::web {

// Constant-time comparison; an empty expected token never matches.
[[nodiscard]] bool token_matches(const std::string& expected, const std::string& given) noexcept;
[[nodiscard]] bool is_loopback_address(const std::string& address) noexcept;
// "localhost", "127.0.0.1", "[::1]", with or without ":port".
[[nodiscard]] bool is_loopback_host(const std::string& host_header) noexcept;
[[nodiscard]] bool may_read(const std::string& expected_token, const std::string& given_token,
                            const std::string& peer_address, const std::string& host_header) noexcept;

struct ListenAddress {
  std::string host;
  int port = 0;
};
// "HOST:PORT" or "[V6]:PORT"; throws std::invalid_argument with the reason.
ListenAddress parse_listen(const std::string& text);
// The token file's first line (trailing whitespace removed); throws std::runtime_error naming the file.
std::string read_token(const std::string& path);

}  // namespace rispa::web

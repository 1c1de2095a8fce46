#include "access.hpp"

#include <fstream>
#include <stdexcept>

namespace rispa::web {

bool token_matches(const std::string& expected, const std::string& given) noexcept {
  if (expected.empty() || expected.size() != given.size()) return false;
  unsigned char difference = 0;
  for (std::size_t i = 0; i < expected.size(); ++i)
    difference |= static_cast<unsigned char>(expected[i] ^ given[i]);
  return difference == 0;
}

bool is_loopback_address(const std::string& address) noexcept {
  return address.rfind("127.", 0) == 0 || address == "::1" || address.rfind("::ffff:127.", 0) == 0;
}

bool is_loopback_host(const std::string& host_header) noexcept {
  std::string host = host_header;
  if (!host.empty() && host.front() == '[') {
    const auto close = host.find(']');
    host = close == std::string::npos ? "" : host.substr(1, close - 1);
  } else if (const auto colon = host.rfind(':'); colon != std::string::npos) {
    host = host.substr(0, colon);
  }
  return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

bool may_read(const std::string& expected_token, const std::string& given_token,
              const std::string& peer_address, const std::string& host_header) noexcept {
  if (token_matches(expected_token, given_token)) return true;
  return is_loopback_address(peer_address) && is_loopback_host(host_header);
}

ListenAddress parse_listen(const std::string& text) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon + 1 == text.size())
    throw std::invalid_argument("--listen is HOST:PORT, e.g. 127.0.0.1:8080");
  ListenAddress address;
  address.host = text.substr(0, colon);
  if (address.host.size() >= 2 && address.host.front() == '[' && address.host.back() == ']')
    address.host = address.host.substr(1, address.host.size() - 2);
  if (address.host.empty()) throw std::invalid_argument("--listen needs a host, e.g. 127.0.0.1:8080");
  const std::string port = text.substr(colon + 1);
  if (port.size() > 5 || port.find_first_not_of("0123456789") != std::string::npos)
    throw std::invalid_argument("--listen: the port is a number in 1..65535");
  address.port = std::stoi(port);
  if (address.port < 1 || address.port > 65535)
    throw std::invalid_argument("--listen: the port is a number in 1..65535");
  return address;
}

std::string read_token(const std::string& path) {
  std::ifstream in(path);
  std::string token;
  if (!in || !std::getline(in, token)) throw std::runtime_error("cannot read the token file " + path);
  while (!token.empty() && (token.back() == ' ' || token.back() == '\r' || token.back() == '\t'))
    token.pop_back();
  if (token.size() < 16) throw std::runtime_error("the token in " + path + " is shorter than 16 characters");
  return token;
}

}  // namespace rispa::web

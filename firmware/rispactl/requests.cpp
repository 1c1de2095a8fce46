#include "requests.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

namespace rispa::ctl {
namespace {

// A whole-string number, or nothing. Integers stay integers so counts and ids are not 15.0.
bool parse_number(const std::string& text, nlohmann::json& out) {
  if (text.empty()) return false;
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  if (text.find_first_of(".eEnN") == std::string::npos) {
    const long long integer = std::strtoll(begin, &end, 10);
    if (errno == 0 && *end == '\0') {
      out = static_cast<int64_t>(integer);
      return true;
    }
  }
  errno = 0;
  const double value = std::strtod(begin, &end);
  if (errno != 0 || *end != '\0' || !std::isfinite(value)) return false;  // rejects nan, inf, 1.5x
  out = value;
  return true;
}

nlohmann::json parse_object(const std::string& text) {
  nlohmann::json value = nlohmann::json::parse(text, nullptr, false);
  if (value.is_discarded() || !value.is_object()) throw UsageError("not a JSON object: " + text);
  return value;
}

}  // namespace

nlohmann::json parse_value(const std::string& text) {
  if (text == "true") return true;
  if (text == "false") return false;
  if (!text.empty() && (text.front() == '[' || text.front() == '{')) {
    nlohmann::json value = nlohmann::json::parse(text, nullptr, false);
    if (value.is_discarded()) throw UsageError("not valid JSON: " + text);
    return value;
  }
  if (text.find(',') != std::string::npos) {
    nlohmann::json list = nlohmann::json::array();
    std::stringstream items(text);
    std::string item;
    while (std::getline(items, item, ',')) {
      if (item.empty()) throw UsageError("empty list element in '" + text + "'");
      list.push_back(parse_value(item));
    }
    if (text.back() == ',') throw UsageError("empty list element in '" + text + "'");
    return list;
  }
  nlohmann::json number;
  if (parse_number(text, number)) return number;
  return text;
}

void add_assignments(nlohmann::json& request, const std::vector<std::string>& assignments) {
  for (const auto& assignment : assignments) {
    const auto equals = assignment.find('=');
    if (equals == std::string::npos || equals == 0) {
      throw UsageError("expected key=value, got '" + assignment + "'");
    }
    const std::string key = assignment.substr(0, equals);
    if (key == "cmd") throw UsageError("'cmd' is set by the subcommand");
    request[key] = parse_value(assignment.substr(equals + 1));
  }
}

nlohmann::json simple_request(const std::string& cmd) { return {{"cmd", cmd}}; }

nlohmann::json program_request(const std::vector<std::string>& args) {
  if (args.empty())
    throw UsageError("program needs a type (peristalsis, preset, regulation, trajectory) or a JSON object");
  nlohmann::json request;
  if (args.size() == 1 && args.front().starts_with('{')) {
    request = parse_object(args.front());
  } else if (args.front().find('=') == std::string::npos) {
    request = {{"type", args.front()}};
    add_assignments(request, {args.begin() + 1, args.end()});
  } else {
    request = nlohmann::json::object();
    add_assignments(request, args);
  }
  if (!request.contains("type")) throw UsageError("program needs a type");
  request["cmd"] = "program";
  return request;
}

nlohmann::json stream_request(const std::vector<std::string>& args) {
  if (args.size() == 1 && args.front().starts_with('{')) {
    nlohmann::json request = parse_object(args.front());
    request["cmd"] = "stream";
    return request;
  }
  if (args.empty()) throw UsageError("stream needs values, e.g. z_mm=1,2,3,4,5");
  nlohmann::json request = nlohmann::json::object();
  add_assignments(request, args);
  request["cmd"] = "stream";
  return request;
}

nlohmann::json inject_request(const std::vector<std::string>& args) {
  if (args.empty() || args.front().find('=') != std::string::npos) {
    throw UsageError("inject needs a fault name first (`rispactl inject list` names them)");
  }
  nlohmann::json request = {{"fault", args.front()}};
  add_assignments(request, {args.begin() + 1, args.end()});
  request["cmd"] = "inject";
  return request;
}

nlohmann::json protocol_request(const std::vector<std::string>& args) {
  static const std::vector<std::string> with_file = {"start", "check"};
  static const std::vector<std::string> without = {"pause", "resume", "skip", "abort"};
  if (args.empty())
    throw UsageError("protocol needs an action: start FILE, check FILE, pause, resume, skip, abort");
  const std::string& action = args.front();
  const bool takes_file = std::find(with_file.begin(), with_file.end(), action) != with_file.end();
  if (!takes_file && std::find(without.begin(), without.end(), action) == without.end()) {
    throw UsageError("unknown protocol action '" + action +
                     "' (start FILE, check FILE, pause, resume, skip, abort)");
  }
  if (args.size() != (takes_file ? 2U : 1U)) {
    throw UsageError(takes_file ? "protocol " + action + " needs one FILE"
                                : "protocol " + action + " takes no arguments");
  }
  nlohmann::json request = {{"cmd", "protocol"}, {"action", action}};
  if (takes_file) request["file"] = std::filesystem::absolute(args[1]).lexically_normal().string();
  return request;
}

nlohmann::json stream_request_from_line(const std::string& line) {
  std::stringstream words(line);
  std::vector<std::string> args;
  std::string word;
  const auto first = line.find_first_not_of(" \t");
  if (first != std::string::npos && line[first] == '{') {
    args.push_back(line.substr(first));
  } else {
    while (words >> word) args.push_back(word);
  }
  return stream_request(args);
}

}  // namespace rispa::ctl

#pragma once
// Turns rispactl's command line into command-socket requests (kept apart from main() so the
// tests can check the requests without a socket). Malformed input throws UsageError.
//
//   program peristalsis frequency_hz=0.05 amplitude_mm=15
//     -> {"cmd":"program","type":"peristalsis","frequency_hz":0.05,"amplitude_mm":15}
//   program '{"type":"preset","name":"dyspepsia"}'   -> the object with "cmd":"program" added
//   stream z_mm=1,2,3,4,5                            -> {"cmd":"stream","z_mm":[1,2,3,4,5]}
//   inject sensor_stuck hcs=2                        -> {"cmd":"inject","fault":"sensor_stuck","hcs":2}
// Values: true/false, numbers (integers stay integers), comma lists -> arrays, [..]/{..} -> JSON,
// anything else a string.

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace rispa::ctl {

class UsageError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

nlohmann::json parse_value(const std::string& text);
// Adds key=value arguments to `request` (throws on a missing '=' or an empty key).
void add_assignments(nlohmann::json& request, const std::vector<std::string>& assignments);

nlohmann::json simple_request(const std::string& cmd);
nlohmann::json program_request(const std::vector<std::string>& args);
nlohmann::json stream_request(const std::vector<std::string>& args);
nlohmann::json inject_request(const std::vector<std::string>& args);
// protocol start FILE | check FILE (FILE made absolute: rispad resolves paths from its own directory)
// | pause | resume | skip | abort  -> {"cmd":"protocol","action":...,"file":...}
nlohmann::json protocol_request(const std::vector<std::string>& args);
// One line of `rispactl stream` input: a JSON object or whitespace-separated key=value pairs.
nlohmann::json stream_request_from_line(const std::string& line);

}  // namespace rispa::ctl

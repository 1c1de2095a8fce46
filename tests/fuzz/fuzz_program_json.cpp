// Fuzzes a `program` request as the command socket receives it (one line of JSON): parsed as the
// server parses it, then program_spec_from_json (the same strict parser as [program]) for one and for
// five HCS, then the reference each accepted program would run (ProgramBuilder::validate against
// config/sim.toml; trajectories are left out: their file is the CSV harness's input).
// Contract: a bad request is a config::ConfigError; the reply carrying its message serialises; building
// the reference throws at most std::exception with a message. Anything else is a finding.

#include <cstddef>
#include <cstdint>
#include <exception>
#include <nlohmann/json.hpp>
#include <string>

#include "fuzz_support.hpp"
#include "rispa/config/section_reader.hpp"
#include "rispa/daemon/configuration.hpp"
#include "rispa/daemon/program.hpp"
#include "rispa/daemon/program_request.hpp"
#include "rispa/service/command_server.hpp"

namespace {

const rispa::daemon::Configuration& sim_configuration() {
  static const rispa::daemon::Configuration configuration =
      rispa::daemon::load_configuration(RISPA_SOURCE_DIR "/config/sim.toml");
  return configuration;
}

// The server sends every error as this reply line; it must serialise whatever the message holds.
void reply_with(const std::string& message) {
  (void)rispa::service::error_reply(message).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

void check_program(const nlohmann::json& request, std::size_t hcs_count) {
  rispa::daemon::ProgramSpec spec;
  try {
    spec = rispa::daemon::program_spec_from_json(request, hcs_count, "request");
  } catch (const rispa::config::ConfigError& error) {
    reply_with(error.what());
    return;
  } catch (const std::exception& error) {
    rispa::fuzz::finding("program request error that is not a ConfigError", error.what());
  }
  const auto& configuration = sim_configuration();
  if (hcs_count != configuration.hcs_count() || spec.kind == rispa::daemon::ProgramKind::trajectory) return;
  try {
    (void)rispa::daemon::ProgramBuilder(configuration).validate(spec);
  } catch (const std::exception& error) {
    reply_with(error.what());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string line(reinterpret_cast<const char*>(data), size);
  const nlohmann::json request = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
  if (request.is_discarded() || !request.is_object()) return 0;  // the server answers these itself
  check_program(request, 1);
  check_program(request, 5);
  return 0;
}

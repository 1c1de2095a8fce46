// Fuzzes the whole configuration loader with the daemon's schema (toml++ parse, the strict section
// reader, [model] [plant] [controller] and every daemon section with its cross-section checks), from
// memory. Contract: a bad file is a config::ConfigError (file, line, key); anything else escaping, or a
// sanitizer report, is a finding.

#include <cstddef>
#include <cstdint>
#include <exception>
#include <string_view>

#include "fuzz_support.hpp"
#include "rispa/config/section_reader.hpp"
#include "rispa/daemon/configuration.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const rispa::daemon::Configuration configuration =
        rispa::daemon::load_configuration_text(text, "fuzz.toml");
    if (configuration.hcs_count() == 0 || configuration.daemon.sensors.size() != configuration.hcs_count()) {
      rispa::fuzz::finding("accepted a configuration whose HCS count does not match its [[sensor]] tables");
    }
  } catch (const rispa::config::ConfigError&) {
    // The expected answer to a bad file.
  } catch (const std::exception& error) {
    rispa::fuzz::finding("configuration error that is not a ConfigError (no file/line/key)", error.what());
  }
  return 0;
}

#include "rispa/daemon/configuration.hpp"

#include <cmath>

#include "rispa/config/section_reader.hpp"
#include "rispa/daemon/daemon_sections_loader.hpp"

namespace rispa::daemon {
namespace {

using config::ConfigError;
using config::SectionReader;

Configuration read_root(const toml::table& root_table, const std::string& file) {
  SectionReader root(root_table, file, "");
  Configuration configuration;
  configuration.path = file;
  {
    auto model = root.table("model");
    configuration.model = model::load_ring_parameters(model);
    if (configuration.model.hcs_count() > kMaxHcs) {
      model.fail("ring_count", "at most " + std::to_string(kMaxHcs) + " HCS are supported");
    }
  }
  configuration.daemon = read_daemon_sections(root, configuration.model.hcs_count());

  const bool simulated = configuration.daemon.backend == Backend::simulation;
  if (simulated) {
    auto plant = root.table("plant");
    configuration.plant = model::load_plant(plant, configuration.model);
  } else if (root.has("plant")) {
    root.fail("plant", "a simulated plant only exists with [hardware] backend = \"sim\"");
  }
  {
    auto controller = root.table("controller");
    configuration.controller = control::load_controller_config(controller);
    const double loop_period_s = static_cast<double>(configuration.daemon.loop.period_ns) * 1e-9;
    if (std::abs(configuration.controller.sample_period_s - loop_period_s) > 1e-9) {
      controller.fail("sample_period_s", "must equal the loop period ([loop] period_ms)");
    }
    if (auto problem = control::validate(configuration.controller)) {
      // validate() answers "key: what is wrong"; point at that key.
      const auto colon = problem->find(':');
      const std::string key = colon == std::string::npos ? "mode" : problem->substr(0, colon);
      controller.fail(key, colon == std::string::npos ? *problem : problem->substr(colon + 2));
    }
  }
  root.reject_unknown_keys();
  return configuration;
}

}  // namespace

Configuration load_configuration(const std::string& path) { return read_root(config::parse_file(path), path); }

Configuration load_configuration_text(std::string_view text, const std::string& source_name) {
  return read_root(config::parse_string(text, source_name), source_name);
}

}  // namespace rispa::daemon

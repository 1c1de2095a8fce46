#pragma once
// The whole configuration file of rispad: the daemon's sections plus [model], [plant] and
// [controller], read by their owners' loaders through the same strict reader. Any problem is a
// config::ConfigError naming the file, the line and the key; the daemon refuses to start.

#include <cstddef>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "rispa/control/controller_config.hpp"
#include "rispa/daemon/daemon_config.hpp"
#include "rispa/daemon/model_in_use.hpp"
#include "rispa/model/params_config.hpp"

namespace rispa::daemon {

// Fixed capacity of the per-period telemetry record (records are copied through a lock-free ring).
inline constexpr std::size_t kMaxHcs = 10;

struct Configuration {
  std::string path;
  DaemonSections daemon;
  model::RingParameters model;
  std::optional<model::PlantConfiguration> plant;  // present exactly when backend = "sim"
  control::ControllerConfig controller;
  // What new plans are built from: `model` until `rispactl reload-model` replaces it (shared: copies of
  // the configuration see the same reloads).
  std::shared_ptr<ModelInUse> model_in_use;

  [[nodiscard]] std::size_t hcs_count() const noexcept { return model.hcs_count(); }
};

// `overrides`: "section.key=value" assignments (rispad --set) applied over the file's values before they are
// read, so the same checks apply; an error about an overridden key names the --set (config/overrides.hpp).
Configuration load_configuration(const std::string& path, std::span<const std::string> overrides = {});
// The same from text (tests; `source_name` stands for the file in messages).
Configuration load_configuration_text(std::string_view text, const std::string& source_name);

}  // namespace rispa::daemon

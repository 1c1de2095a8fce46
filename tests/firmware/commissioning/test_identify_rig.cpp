// rispactl identify's session against a scripted rispad (a Requester that answers as rispad would): what
// it does when rispad stops making progress, which a real daemon does not do on demand.

#include <catch2/catch.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "identify_rig.hpp"

using nlohmann::json;

TEST_CASE("identify disarms a rispad that stops recording and writes nothing", "[commissioning][identify]") {
  const json hcs = {{"mass_kg", 0.025},
                    {"stiffness_n_per_m", 300.0},
                    {"damping_n_s_per_m", 150.0},
                    {"regulator_lag_s", 0.05}};
  std::vector<std::string> asked;
  int collects = 0;
  const rispa::commissioning::Requester rispad = [&](const json& request) -> json {
    const std::string cmd = request.at("cmd");
    asked.push_back(cmd + ":" + request.value("action", ""));
    if (cmd == "disarm") return {{"ok", true}, {"state", "idle"}};
    const std::string action = request.at("action");
    if (action == "info") {
      return {{"ok", true},   {"hcs", 1},          {"period_s", 0.02}, {"model", json::array({hcs})},
              {"config", ""}, {"model_source", ""}};
    }
    if (action == "start") return {{"ok", true}, {"duration_s", 111.0}};
    // Two periods recorded, then nothing more while rispad still says it runs.
    const bool first = collects++ == 0;
    return {{"ok", true},
            {"state", "running"},
            {"collected", 2},
            {"samples",
             {{"phase", first ? json{1, 1} : json::array()},
              {"t_s", first ? json{0.0, 0.02} : json::array()},
              {"command_kpa", first ? json{0.0, 1.0} : json::array()},
              {"position_mm", first ? json{0.0, 0.0} : json::array()}}}};
  };
  rispa::commissioning::IdentifyRigOptions options;
  options.stalled_after = std::chrono::milliseconds(300);
  std::ostringstream out;
  CHECK(rispa::commissioning::identify_rig(rispad, options, out) == 1);
  INFO(out.str());
  CHECK(out.str().find("identification stalled: no sample for 300 ms (at t = 0.020000 s of 111.000000 s); "
                       "rispactl disarmed rispad; nothing written") != std::string::npos);
  REQUIRE(!asked.empty());
  CHECK(asked.back() == "disarm:");
  CHECK(collects >= 3);  // polled at its 100 ms pace until the stall counted
}

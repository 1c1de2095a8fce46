#pragma once
// The commissioning steps as an operator runs them, through rispactl against a rispad process: shared by
// the process tests (commissioning_process_tests).

#include <catch2/catch.hpp>
#include <string>

#include "rispactl_run.hpp"
#include "rispad_instance.hpp"

namespace rispa::testing {

// Once `rispad` is idle, `rispactl calibrate sensors --non-interactive` on it (its output in `out_file`):
// the first step of commissioning a random rig. REQUIREs that both happen.
inline void calibrate_sensors_when_idle(RispadInstance& rispad, const std::string& out_file) {
  REQUIRE(rispad.wait_state("idle").value("state", "") == "idle");
  const Ctl run = rispactl(rispad.socket(), "calibrate sensors --non-interactive", out_file);
  INFO(run.out);
  REQUIRE(run.code == 0);
}

}  // namespace rispa::testing

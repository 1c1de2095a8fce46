#pragma once
// The in-process rigs' stepping (tests/firmware/daemon/sim_rig.hpp, tests/drivers/kernel/guest_gpio_rig.hpp):
// the control loop run one period at a time on a virtual clock, the test thread in the control thread's
// place.

#include "rispa/daemon/control_loop.hpp"
#include "rispa/service/periodic_clock.hpp"

namespace rispa::testing {

inline void step_loop(daemon::ControlLoop& loop, service::VirtualClock& clock, int periods) {
  for (int i = 0; i < periods; ++i) loop.cycle(clock.wait_next());
}

// Steps until `state` (at most max_periods); returns the periods it took, -1 if never.
inline int step_loop_until(daemon::ControlLoop& loop, service::VirtualClock& clock, daemon::State state,
                           int max_periods) {
  for (int i = 1; i <= max_periods; ++i) {
    step_loop(loop, clock, 1);
    if (loop.state() == state) return i;
  }
  return -1;
}

}  // namespace rispa::testing

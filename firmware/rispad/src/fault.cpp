#include "rispa/daemon/fault.hpp"

namespace rispa::daemon {
const char* fault_name(Fault fault) noexcept {
  switch (fault) {
    case Fault::sensor_bus:
      return "sensor_bus";
    case Fault::sensor_stale:
      return "sensor_stale";
    case Fault::sensor_identity:
      return "sensor_identity";
    case Fault::sensor_saturated:
      return "sensor_saturated";
    case Fault::can_bus_off:
      return "can_bus_off";
    case Fault::heartbeat_lost:
      return "heartbeat_lost";
    case Fault::valve_node_emcy:
      return "valve_node_emcy";
    case Fault::actuation_missed:
      return "actuation_missed";
    case Fault::estop:
      return "estop";
    case Fault::envelope_pressure:
      return "envelope_pressure";
    case Fault::envelope_stroke:
      return "envelope_stroke";
    case Fault::rt_setup:
      return "rt_setup";
    case Fault::exception:
      return "exception";
    case Fault::signal:
      return "signal";
    case Fault::estimator:
      return "estimator";
    case Fault::self_test:
      return "self_test";
    case Fault::hardware:
      return "hardware";
    case Fault::valve_stuck_open:
      return "valve_stuck_open";
    case Fault::pressure_feedback:
      return "pressure_feedback";
    case Fault::plan_behind:
      return "plan_behind";
    case Fault::reference_file:
      return "reference_file";
    case Fault::pressure_saturated:
      return "pressure_saturated";
  }
  return "unknown";
}

const char* first_fault_name(FaultMask mask) noexcept {
  for (int i = 0; i < kFaultCount; ++i) {
    const FaultMask b = FaultMask{1} << i;
    if ((mask & b) != 0) return fault_name(static_cast<Fault>(b));
  }
  return "";
}

std::string describe_faults(FaultMask mask) {
  std::string out;
  for (int i = 0; i < kFaultCount; ++i) {
    const FaultMask b = FaultMask{1} << i;
    if ((mask & b) == 0) continue;
    if (!out.empty()) out += '|';
    out += fault_name(static_cast<Fault>(b));
  }
  return out;
}

}  // namespace rispa::daemon

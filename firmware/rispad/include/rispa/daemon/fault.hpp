#pragma once
// Fault causes as bits (several can be active at once; the first one latched is the reason
// reported in status). Allocation-free: names are string literals.

#include <cstdint>
#include <string>

namespace rispa::daemon {

enum class Fault : uint32_t {
  sensor_bus = 1U << 0,        // NACK / I/O error on a sensor, or one not yet recovered from it
  sensor_stale = 1U << 1,      // a sensor returns the same sample for too long (stuck)
  sensor_identity = 1U << 2,   // wrong ID or configuration read-back mismatch
  sensor_saturated = 1U << 3,  // counts at full scale, position unknown
  can_bus_off = 1U << 4,
  heartbeat_lost = 1U << 5,
  valve_node_emcy = 1U << 6,
  actuation_missed = 1U << 7,  // set-points not sent (ENOBUFS/EAGAIN) for too many periods
  estop = 1U << 8,
  envelope_pressure = 1U << 9,   // measured pressure above p_trip
  envelope_stroke = 1U << 10,    // position outside the stroke guard
  rt_setup = 1U << 11,           // real-time set-up failed and the policy is "refuse"
  exception = 1U << 12,          // an exception escaped a thread
  signal = 1U << 13,             // SIGTERM / SIGINT
  estimator = 1U << 14,          // non-finite estimate or command
  self_test = 1U << 15,          // self-test failed at boot
  hardware = 1U << 16,           // any other failure reported by the hardware layer
  valve_stuck_open = 1U << 17,   // a channel's outlet pressure stays above its set-point
  pressure_feedback = 1U << 18,  // no pressure feedback (TPDO) from the valve node
  plan_behind = 1U << 19,     // the plan's builder had not built the gains of the current sample (real time)
  reference_file = 1U << 20,  // the program's trajectory file changed or failed to read while it ran
  pressure_saturated = 1U << 21,  // a channel at its pressure limit for [limits] saturation_fault_s
};

using FaultMask = uint32_t;
// How many bits Fault has (its names and log texts are tables of this size).
inline constexpr int kFaultCount = 22;

[[nodiscard]] constexpr FaultMask bit(Fault fault) noexcept { return static_cast<FaultMask>(fault); }

// The name of the lowest set bit ("" when none).
[[nodiscard]] const char* fault_name(Fault fault) noexcept;
[[nodiscard]] const char* first_fault_name(FaultMask mask) noexcept;
// "a|b|c" for every set bit (not for the control thread).
[[nodiscard]] std::string describe_faults(FaultMask mask);

}  // namespace rispa::daemon

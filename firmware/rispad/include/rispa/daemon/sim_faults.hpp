#pragma once
// Run-time fault injection into the simulated rig (`rispactl inject FAULT [hcs=N]`, the socket
// command "inject"): every fault the mock devices of drivers/sim can produce, by name. The command
// side only posts a request word; the control thread applies it to the mock devices at the start of
// its next period (SimTransports::begin_period), so no device is touched from another thread and
// the control thread takes no lock and allocates nothing.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

namespace rispa::daemon {

enum class SimFault : uint8_t {
  clear,                // undo every injected fault that persists (NACK and ENOBUFS bursts end by themselves)
  sensor_nack,          // the next 3 transfers on the sensor's I2C bus are not acknowledged
  sensor_disconnected,  // the sensor stops answering its address
  sensor_stuck,         // PS_DATA frozen
  sensor_wrong_id,      // another part at 0x60
  sensor_saturated,     // PS_DATA at full scale
  mux_error,            // the sensor's TCA9548A stops answering
  can_bus_off,          // the CAN controller goes bus-off
  can_error_passive,    // the CAN controller goes error-passive
  can_errors,        // the CAN controller's error counters climb to 100 (error-warning): a warning, no fault
  heartbeat_lost,    // the valve node stops sending heartbeats
  node_reset,        // the valve node resets (boot-up, pre-operational)
  emcy,              // the valve node sends EMCY 0x5000 (device hardware)
  missed_actuation,  // the next 2 CAN sends fail with ENOBUFS
  enable_line_failed,  // the valve_enable GPIO line fails (every call errors)
  estop,               // the e-stop is pressed
  valve_stuck_open,    // the HCS's regulator passes full supply
};

struct SimFaultInfo {
  SimFault fault;
  const char* name;   // as typed: rispactl inject sensor_stuck hcs=2
  bool per_hcs;       // takes hcs=N (default 1)
  const char* trips;  // the daemon fault it ends in (fault.hpp names; "" for clear)
};

[[nodiscard]] std::span<const SimFaultInfo> sim_faults() noexcept;
[[nodiscard]] const SimFaultInfo* find_sim_fault(std::string_view name) noexcept;

// One request at a time, from the command side (serialised by the caller) to the control thread. A
// request may be scheduled on the program clock: it waits until a running program's time reaches
// at_program_t_s (a fault at a known moment of an identification or a protocol, however fast a
// virtual-time rig runs). A later request replaces one still waiting.
class SimFaultRequests {
 public:
  // Command side: returns the sequence number to wait for with applied().
  uint64_t post(SimFault fault, std::size_t hcs_index,
                std::optional<double> at_program_t_s = std::nullopt) noexcept;
  [[nodiscard]] bool applied(uint64_t sequence) const noexcept {
    return applied_.load(std::memory_order_acquire) >= sequence;
  }
  // Control thread: the request due now, if any; marks it applied. running_program_t_s is the
  // running program's time (none while no program runs: a scheduled request keeps waiting).
  bool take(SimFault& fault, std::size_t& hcs_index,
            std::optional<double> running_program_t_s = std::nullopt) noexcept;

 private:
  std::atomic<uint64_t> word_{0};  // sequence << 16 | fault << 8 | hcs_index
  // (sequence & 0xFFFFFFFF) << 32 | at_program_ms (kAtOnce: at once), tagged with the sequence so a
  // request is never taken with another's schedule.
  std::atomic<uint64_t> schedule_{0};
  uint64_t next_sequence_ = 1;   // command side only
  uint64_t taken_sequence_ = 0;  // control thread only
  std::atomic<uint64_t> applied_{0};
};

}  // namespace rispa::daemon

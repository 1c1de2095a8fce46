#include "rispa/daemon/sim_faults.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace rispa::daemon {
namespace {

constexpr uint64_t kAtOnce = 0xFFFFFFFFU;

constexpr std::array<SimFaultInfo, 17> kFaults{{
    {SimFault::clear, "clear", false, ""},
    {SimFault::sensor_nack, "sensor_nack", true, "sensor_bus"},
    {SimFault::sensor_disconnected, "sensor_disconnected", true, "sensor_bus"},
    {SimFault::sensor_stuck, "sensor_stuck", true, "sensor_stale"},
    {SimFault::sensor_wrong_id, "sensor_wrong_id", true, "sensor_identity"},
    {SimFault::sensor_saturated, "sensor_saturated", true, "sensor_saturated"},
    {SimFault::mux_error, "mux_error", true, "sensor_bus"},
    {SimFault::can_bus_off, "can_bus_off", false, "can_bus_off"},
    {SimFault::can_error_passive, "can_error_passive", false, "can_bus_off"},
    {SimFault::can_errors, "can_errors", false, ""},
    {SimFault::heartbeat_lost, "heartbeat_lost", false, "heartbeat_lost"},
    {SimFault::node_reset, "node_reset", false, "heartbeat_lost"},
    {SimFault::emcy, "emcy", false, "valve_node_emcy"},
    {SimFault::missed_actuation, "missed_actuation", false, "actuation_missed"},
    {SimFault::enable_line_failed, "enable_line_failed", false, "actuation_missed"},
    {SimFault::estop, "estop", false, "estop"},
    {SimFault::valve_stuck_open, "valve_stuck_open", true, "valve_stuck_open"},
}};

}  // namespace

std::span<const SimFaultInfo> sim_faults() noexcept { return kFaults; }

const SimFaultInfo* find_sim_fault(std::string_view name) noexcept {
  for (const SimFaultInfo& info : kFaults) {
    if (name == info.name) return &info;
  }
  return nullptr;
}

uint64_t SimFaultRequests::post(SimFault fault, std::size_t hcs_index,
                                std::optional<double> at_program_t_s) noexcept {
  const uint64_t sequence = next_sequence_++;
  // The command side bounds at_program_t_s (inject_command); the clamp keeps a schedule a schedule.
  const uint64_t at_ms =
      at_program_t_s ? std::min(static_cast<uint64_t>(std::llround(*at_program_t_s * 1e3)), kAtOnce - 1)
                     : kAtOnce;
  schedule_.store((sequence & 0xFFFFFFFFU) << 32 | at_ms, std::memory_order_release);
  word_.store(sequence << 16 | static_cast<uint64_t>(fault) << 8 | (hcs_index & 0xFFU),
              std::memory_order_release);
  return sequence;
}

bool SimFaultRequests::take(SimFault& fault, std::size_t& hcs_index,
                            std::optional<double> running_program_t_s) noexcept {
  const uint64_t word = word_.load(std::memory_order_acquire);
  const uint64_t sequence = word >> 16;
  if (sequence == taken_sequence_) return false;
  const uint64_t schedule = schedule_.load(std::memory_order_acquire);
  if (schedule >> 32 != (sequence & 0xFFFFFFFFU)) return false;  // half posted: whole at the next period
  const uint64_t at_ms = schedule & 0xFFFFFFFFU;
  if (at_ms != kAtOnce &&
      !(running_program_t_s && *running_program_t_s * 1e3 >= static_cast<double>(at_ms) - 0.5)) {
    return false;
  }
  taken_sequence_ = sequence;
  fault = static_cast<SimFault>((word >> 8) & 0xFFU);
  hcs_index = static_cast<std::size_t>(word & 0xFFU);
  applied_.store(sequence, std::memory_order_release);
  return true;
}

}  // namespace rispa::daemon

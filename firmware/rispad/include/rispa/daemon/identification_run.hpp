#pragma once
// The identify program's open-loop commands (README.md, "Identifying the model"): the HCS to identify are
// excited one after the other, one per phase (HCS i in phase i, the telemetry's `phase` column), each with
// control/excitation.hpp's excitation at its own level; every other HCS is commanded 0 kPa (vented). The
// commands go through the same output shaper, envelope guard, stroke limits and fault path as a controller's.
// Built off the control thread (ProgramBuilder); command_kpa() is allocation-free.

#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "rispa/control/excitation.hpp"

namespace rispa::daemon {

class IdentificationRun {
 public:
  // `excitations`: one per HCS of the ring; `order`: the 0-based HCS excited, in turn.
  IdentificationRun(std::vector<control::Excitation> excitations, std::vector<std::size_t> order)
      : excitations_(std::move(excitations)), order_(std::move(order)) {}

  [[nodiscard]] double duration_s() const noexcept {
    return static_cast<double>(order_.size()) * control::Excitation::duration_s();
  }
  [[nodiscard]] const std::vector<std::size_t>& order() const noexcept { return order_; }

  // The commands at program time t_s (one per HCS in `command_kpa`); returns the excited HCS's 1-based
  // index, its phase (0 after the end, everything vented).
  [[nodiscard]] uint16_t command_kpa(double t_s, std::span<double> command_kpa) const noexcept {
    for (double& p : command_kpa) p = 0.0;
    const double per_hcs_s = control::Excitation::duration_s();
    if (!(t_s >= 0.0) || t_s >= duration_s()) return 0;
    const auto turn = static_cast<std::size_t>(t_s / per_hcs_s);
    if (turn >= order_.size()) return 0;
    const std::size_t hcs = order_[turn];
    if (hcs < command_kpa.size())
      command_kpa[hcs] = excitations_[hcs].command_kpa(t_s - static_cast<double>(turn) * per_hcs_s);
    return static_cast<uint16_t>(hcs + 1);
  }

 private:
  std::vector<control::Excitation> excitations_;
  std::vector<std::size_t> order_;
};

}  // namespace rispa::daemon

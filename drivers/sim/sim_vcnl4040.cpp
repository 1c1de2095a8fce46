#include "drivers/sim/sim_vcnl4040.hpp"

#include <cmath>

#include "drivers/vcnl4040/registers.hpp"

namespace rispa::drivers::sim {

namespace v = vcnl4040;

void SimVcnl4040::power_up() noexcept {
  regs_.fill(0);
  regs_[v::reg::kAlsConf] = v::kAlsSd;  // ALS shut down
  regs_[v::reg::kPsConf12] = v::kPsSd;  // PS shut down: no data until switched on
  regs_[v::reg::kId] = faults_.wrong_id ? kOtherPartId : v::kDeviceId;
  sampling_ = false;
  sample_scheduled_ = false;
}

bool SimVcnl4040::powered_on() const noexcept { return (regs_[v::reg::kPsConf12] & v::kPsSd) == 0; }

void SimVcnl4040::set_faults(const SensorFaults& faults) noexcept {
  // Reconnecting a sensor, or swapping the part, powers it up from scratch.
  const bool power_cycle =
      (faults_.disconnected && !faults.disconnected) || faults_.wrong_id != faults.wrong_id;
  faults_ = faults;
  if (power_cycle) power_up();
}

IoStatus SimVcnl4040::write_word(std::uint8_t reg, std::uint16_t value) noexcept {
  if (reg <= v::reg::kPsThdh) {
    regs_[reg] = value;
    if (reg == v::reg::kPsConf12) {
      const bool on = (value & v::kPsSd) == 0;
      if (on && !sampling_) {
        // The first measurement completes one sample period after switch-on.
        const v::PsConf12 conf = v::decode_ps_conf12(value);
        next_sample_ = now_ + std::chrono::nanoseconds(static_cast<std::int64_t>(
                                  v::sample_period_ms(conf.integration_time, conf.duty) * 1e6));
        sample_scheduled_ = true;
      }
      sampling_ = on;
    }
  }
  // Writes to the read-only data registers are acknowledged and ignored, as on the part.
  return IoStatus::ok;
}

IoResult<std::uint16_t> SimVcnl4040::read_word(std::uint8_t reg) noexcept {
  if (reg > v::reg::kId) return {IoStatus::ok, 0};
  return {IoStatus::ok, regs_[reg]};
}

void SimVcnl4040::advance_to(std::chrono::nanoseconds now, PlantPort& plant) noexcept {
  now_ = now;
  if (!sampling_ || !sample_scheduled_ || now < next_sample_) return;
  const v::PsConf12 conf = v::decode_ps_conf12(regs_[v::reg::kPsConf12]);
  const v::PsConf3Ms conf3 = v::decode_ps_conf3_ms(regs_[v::reg::kPsConf3Ms]);
  const auto period = std::chrono::nanoseconds(
      static_cast<std::int64_t>(v::sample_period_ms(conf.integration_time, conf.duty) * 1e6));
  // Catch up: only the newest sample is visible in PS_DATA.
  while (next_sample_ <= now) next_sample_ += period;
  if (faults_.stuck) return;
  const double full_scale = v::full_scale_counts(conf.output_16bit);
  double counts = 0.0;
  if (faults_.saturated) {
    counts = full_scale;
  } else {
    const double gain = v::gain_vs_reference(conf.integration_time, conf3.led_current, conf3.multi_pulse);
    counts = std::round(plant.proximity_counts(plant_channel_, gain)) - regs_[v::reg::kPsCanc];
  }
  if (!(counts > 0.0)) counts = 0.0;
  if (counts > full_scale) counts = full_scale;
  regs_[v::reg::kPsData] = static_cast<std::uint16_t>(counts);
}

}  // namespace rispa::drivers::sim

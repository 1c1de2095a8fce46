#include "drivers/vcnl4040/vcnl4040.hpp"

#include <sstream>
#include <stdexcept>
#include <utility>

namespace rispa::drivers::vcnl4040 {

namespace {
// The hot path relies on both: an empty calibration table is read at front(), and a mux driver
// without a configured channel dereferences the empty optional.
SensorConfig checked(SensorConfig config, const tca9548a::Tca9548a* mux) {
  if (auto error = config.validate()) throw std::invalid_argument(*error);
  if ((mux != nullptr) != config.mux.has_value()) {
    throw std::invalid_argument("sensor " + config.name +
                                (config.mux ? ": configured behind a mux but given no mux driver"
                                            : ": given a mux driver but configured without a mux"));
  }
  return config;
}
}  // namespace

Vcnl4040::Vcnl4040(SensorConfig config, I2cBus& bus, tca9548a::Tca9548a* mux)
    : config_(checked(std::move(config), mux)),
      calibration_(config_.calibration),
      init_table_(init_table(config_)),
      full_scale_(full_scale_counts(config_.output_16bit)),
      device_(bus, kAddress),
      mux_(mux),
      health_(config_.recovery_periods) {
  published_status_.set(SensorStatus::not_initialised);
}

SensorStatus Vcnl4040::from_io(IoStatus status) noexcept {
  switch (status) {
    case IoStatus::ok:
      return SensorStatus::ok;
    case IoStatus::address_nack:
      return SensorStatus::disconnected;
    case IoStatus::mismatch:
      return SensorStatus::config_mismatch;
    default:
      return SensorStatus::nack;
  }
}

SensorStatus Vcnl4040::select_channel() noexcept {
  if (mux_ == nullptr) return SensorStatus::ok;
  return mux_->select(config_.mux->channel) == IoStatus::ok ? SensorStatus::ok : SensorStatus::mux_error;
}

SensorStatus Vcnl4040::configure() noexcept {
  initialised_ = false;
  inits_.increment();
  if (const SensorStatus s = select_channel(); s != SensorStatus::ok) return s;
  const IoResult<std::uint16_t> id = device_.read_word(reg::kId);
  if (!id.ok()) return from_io(id.status);
  if (id.value != kDeviceId) return SensorStatus::wrong_id;
  for (const RegisterWrite& w : init_table_) {
    if (const IoStatus s = device_.write_word(w.reg, w.value); s != IoStatus::ok) return from_io(s);
  }
  for (const RegisterWrite& w : init_table_) {
    const IoResult<std::uint16_t> r = device_.read_word(w.reg);
    if (!r.ok()) return from_io(r.status);
    if (r.value != w.value) return SensorStatus::config_mismatch;
  }
  initialised_ = true;
  awaiting_sample_ = true;
  unchanged_periods_ = 0;
  return SensorStatus::ok;
}

void Vcnl4040::record(SensorStatus status) noexcept {
  switch (status) {
    case SensorStatus::nack:
      nacks_.increment();
      break;
    case SensorStatus::disconnected:
      disconnects_.increment();
      break;
    case SensorStatus::mux_error:
      mux_errors_.increment();
      break;
    case SensorStatus::wrong_id:
      wrong_ids_.increment();
      break;
    case SensorStatus::config_mismatch:
      config_mismatches_.increment();
      break;
    case SensorStatus::stuck:
      stuck_events_.increment();
      break;
    case SensorStatus::saturated:
      saturations_.increment();
      break;
    default:
      break;
  }
  // A transfer error may have left the mux anywhere: select again next time.
  if (mux_ != nullptr && status != SensorStatus::stuck && status != SensorStatus::saturated)
    mux_->invalidate();
  // A device that went away may come back powered up: start again from the ID check. (configure()
  // itself leaves initialised_ false on any failure.)
  if (status == SensorStatus::disconnected) initialised_ = false;
  published_status_.set(status);
}

SensorStatus Vcnl4040::init() noexcept {
  const SensorStatus status = configure();
  if (status != SensorStatus::ok) {
    record(status);
    return status;
  }
  published_status_.set(SensorStatus::not_initialised);
  return status;
}

RangeReading Vcnl4040::fail(SensorStatus status, std::uint16_t counts) noexcept {
  health_.update(false);
  record(status);
  return {counts, calibration_.distance_mm(counts), status};
}

RangeReading Vcnl4040::collect() noexcept {
  periods_.increment();
  if (!initialised_) {
    const SensorStatus status = configure();
    if (status != SensorStatus::ok) return fail(status, 0);
    // Configured this period: the first sample is not ready yet.
    health_.update(false);
    published_status_.set(SensorStatus::not_initialised);
    return {0, 0.0, SensorStatus::not_initialised};
  }
  if (const SensorStatus s = select_channel(); s != SensorStatus::ok) return fail(s, 0);

  const IoResult<std::uint16_t> conf = device_.read_word(reg::kPsConf12);
  if (!conf.ok()) return fail(from_io(conf.status), 0);
  // PS_CONF1/2 is the last word of the init table (the one that switches the sensor on).
  if (conf.value != init_table_.back().value) {
    // Reset (PS_SD back to 1) or another part: re-initialise now, report what was found.
    const SensorStatus reinit = configure();
    return fail(reinit == SensorStatus::ok ? SensorStatus::config_mismatch : reinit, 0);
  }

  const IoResult<std::uint16_t> data = device_.read_word(reg::kPsData);
  if (!data.ok()) return fail(from_io(data.status), 0);
  const std::uint16_t counts = data.value;
  if (awaiting_sample_) {
    if (counts == 0) {
      // Switched on, but the first sample has not completed: nothing to report, not a good period.
      health_.update(false);
      published_status_.set(SensorStatus::not_initialised);
      return {0, 0.0, SensorStatus::not_initialised};
    }
    awaiting_sample_ = false;
  }
  if (counts >= full_scale_) return fail(SensorStatus::saturated, counts);
  if (config_.stuck_periods > 0) {
    unchanged_periods_ = counts == last_counts_ ? unchanged_periods_ + 1 : 0;
    last_counts_ = counts;
    if (unchanged_periods_ >= config_.stuck_periods) return fail(SensorStatus::stuck, counts);
  }

  const SensorStatus status = health_.update(true) ? SensorStatus::ok : SensorStatus::recovering;
  published_status_.set(status);
  published_counts_.set(counts);
  return {counts, calibration_.distance_mm(counts), status};
}

std::string Vcnl4040::status() const {
  std::ostringstream out;
  out << config_.name << " (" << config_.bus_path;
  if (config_.mux) {
    out << " mux 0x" << std::hex << int{config_.mux->address} << std::dec << " ch "
        << int{config_.mux->channel};
  }
  out << "): " << to_string(published_status_.get()) << ", counts " << published_counts_.get() << ", periods "
      << periods_.get() << ", inits " << inits_.get() << ", nack " << nacks_.get() << ", disconnected "
      << disconnects_.get() << ", mux errors " << mux_errors_.get() << ", wrong id " << wrong_ids_.get()
      << ", config mismatch " << config_mismatches_.get() << ", stuck " << stuck_events_.get()
      << ", saturated " << saturations_.get();
  return out.str();
}

}  // namespace rispa::drivers::vcnl4040

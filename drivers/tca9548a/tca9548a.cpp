#include "drivers/tca9548a/tca9548a.hpp"

namespace rispa::drivers::tca9548a {

namespace {
constexpr std::uint8_t kAllOff = 0x08;  // cache value for "control byte 0"
}

IoStatus Tca9548a::write_control(std::uint8_t value) noexcept {
  select_writes_.increment();
  IoStatus status = device_.write_byte(value);
  if (status == IoStatus::ok) {
    // Read back: a corrupted write could connect the wrong channel, and then another sensor's
    // counts would be attributed to this one.
    const IoResult<std::uint8_t> readback = device_.read_byte();
    status = !readback.ok() ? readback.status : (readback.value == value ? IoStatus::ok : IoStatus::mismatch);
  }
  if (status != IoStatus::ok) {
    errors_.increment();
    selected_ = kNone;
  }
  return status;
}

IoStatus Tca9548a::select(std::uint8_t channel) noexcept {
  if (selected_ == channel && shared_->active == this) return IoStatus::ok;
  if (shared_->active != nullptr && shared_->active != this) {
    const IoStatus status = shared_->active->deselect();
    if (status != IoStatus::ok) return status;
  }
  // Until the write is confirmed this mux may have some channel connected.
  shared_->active = this;
  const IoStatus status = write_control(control_byte(channel));
  if (status == IoStatus::ok) selected_ = channel;
  return status;
}

IoStatus Tca9548a::deselect() noexcept {
  const IoStatus status = write_control(0);
  if (status == IoStatus::ok) {
    selected_ = kAllOff;
    if (shared_->active == this) shared_->active = nullptr;
  }
  return status;
}

}  // namespace rispa::drivers::tca9548a

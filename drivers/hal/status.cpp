#include "drivers/hal/status.hpp"

#include <cerrno>

#include "drivers/hal/can.hpp"
#include "drivers/hal/pressure_output_array.hpp"
#include "drivers/hal/range_sensor_array.hpp"

namespace rispa::drivers {

std::string_view to_string(IoStatus status) noexcept {
  switch (status) {
    case IoStatus::ok:
      return "ok";
    case IoStatus::would_block:
      return "would_block";
    case IoStatus::no_buffer:
      return "no_buffer";
    case IoStatus::address_nack:
      return "address_nack";
    case IoStatus::data_nack:
      return "data_nack";
    case IoStatus::arbitration_lost:
      return "arbitration_lost";
    case IoStatus::timeout:
      return "timeout";
    case IoStatus::network_down:
      return "network_down";
    case IoStatus::no_device:
      return "no_device";
    case IoStatus::unsupported:
      return "unsupported";
    case IoStatus::invalid:
      return "invalid";
    case IoStatus::mismatch:
      return "mismatch";
    case IoStatus::other:
      return "other";
  }
  return "unknown";
}

namespace {
IoStatus common_from_errno(int error_number) noexcept {
  switch (error_number) {
    case 0:
      return IoStatus::ok;
    case ETIMEDOUT:
      return IoStatus::timeout;
    case ENODEV:
    case ENOENT:
      return IoStatus::no_device;
    case EOPNOTSUPP:
      return IoStatus::unsupported;
    case EINVAL:
    case EBADF:
      return IoStatus::invalid;
    default:
      return IoStatus::other;
  }
}
}  // namespace

IoStatus i2c_status_from_errno(int error_number) noexcept {
  switch (error_number) {
    case ENXIO:
      return IoStatus::address_nack;
    case EREMOTEIO:
    case EIO:
    case EPROTO:  // SMBus PEC or a malformed reply
    case EBADMSG:
      return IoStatus::data_nack;
    case EAGAIN:
      return IoStatus::arbitration_lost;
    default:
      return common_from_errno(error_number);
  }
}

IoStatus socket_status_from_errno(int error_number) noexcept {
  switch (error_number) {
    case EAGAIN:
      return IoStatus::would_block;
    case ENOBUFS:
      return IoStatus::no_buffer;
    case ENETDOWN:
    case ENXIO:
      return IoStatus::network_down;
    default:
      return common_from_errno(error_number);
  }
}

std::string_view to_string(SensorStatus status) noexcept {
  switch (status) {
    case SensorStatus::ok:
      return "ok";
    case SensorStatus::recovering:
      return "recovering";
    case SensorStatus::not_initialised:
      return "not_initialised";
    case SensorStatus::nack:
      return "nack";
    case SensorStatus::disconnected:
      return "disconnected";
    case SensorStatus::mux_error:
      return "mux_error";
    case SensorStatus::wrong_id:
      return "wrong_id";
    case SensorStatus::config_mismatch:
      return "config_mismatch";
    case SensorStatus::stuck:
      return "stuck";
    case SensorStatus::saturated:
      return "saturated";
  }
  return "unknown";
}

std::string_view to_string(LinkStatus status) noexcept {
  switch (status) {
    case LinkStatus::ok:
      return "ok";
    case LinkStatus::recovering:
      return "recovering";
    case LinkStatus::not_started:
      return "not_started";
    case LinkStatus::heartbeat_lost:
      return "heartbeat_lost";
    case LinkStatus::not_operational:
      return "not_operational";
    case LinkStatus::emergency:
      return "emergency";
    case LinkStatus::bus_off:
      return "bus_off";
    case LinkStatus::error_passive:
      return "error_passive";
    case LinkStatus::missed_actuation:
      return "missed_actuation";
    case LinkStatus::io_error:
      return "io_error";
  }
  return "unknown";
}

std::string_view to_string(CanBusState state) noexcept {
  switch (state) {
    case CanBusState::unknown:
      return "unknown";
    case CanBusState::error_active:
      return "error_active";
    case CanBusState::error_warning:
      return "error_warning";
    case CanBusState::error_passive:
      return "error_passive";
    case CanBusState::bus_off:
      return "bus_off";
    case CanBusState::stopped:
      return "stopped";
    case CanBusState::sleeping:
      return "sleeping";
  }
  return "unknown";
}

std::string_view to_string(ChannelStatus status) noexcept {
  switch (status) {
    case ChannelStatus::ok:
      return "ok";
    case ChannelStatus::no_feedback:
      return "no_feedback";
    case ChannelStatus::stuck_open:
      return "stuck_open";
  }
  return "unknown";
}

}  // namespace rispa::drivers

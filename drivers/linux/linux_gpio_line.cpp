#include "drivers/linux/linux_gpio_line.hpp"

#include <fcntl.h>
#include <gpiod.h>

#include <cerrno>
#include <system_error>

namespace rispa::drivers::linux_backend {

namespace {
// Bounds one drain if the line bounces wildly; the rest is read next period.
constexpr std::uint32_t kMaxEventsPerDrain = 64;

[[noreturn]] void throw_errno(const std::string& what) {
  throw std::system_error(errno, std::generic_category(), what);
}

// "GPIO line 27 of gpiochip0 (54 lines)": a wrong offset or chip shows in the start-up error.
std::string describe_line(LinuxGpioChip& chip, unsigned offset) {
  return "GPIO line " + std::to_string(offset) + " of " + ::gpiod_chip_name(chip.handle()) + " (" +
         std::to_string(::gpiod_chip_num_lines(chip.handle())) + " lines)";
}

gpiod_line* get_line(LinuxGpioChip& chip, unsigned offset) {
  gpiod_line* line = ::gpiod_chip_get_line(chip.handle(), offset);
  if (line == nullptr) throw_errno(describe_line(chip, offset));
  return line;
}
}  // namespace

bool gpio_chip_exists(const std::string& name_or_path) noexcept {
  gpiod_chip* chip = ::gpiod_chip_open_lookup(name_or_path.c_str());
  if (chip == nullptr) return false;
  ::gpiod_chip_close(chip);
  return true;
}

LinuxGpioChip::LinuxGpioChip(const std::string& name_or_path)
    : chip_(::gpiod_chip_open_lookup(name_or_path.c_str())) {
  if (chip_ == nullptr) throw_errno("GPIO chip " + name_or_path);
}

LinuxGpioChip::~LinuxGpioChip() { ::gpiod_chip_close(chip_); }

std::unique_ptr<LinuxGpioLine> LinuxGpioLine::output(LinuxGpioChip& chip, const gpio::LineConfig& config,
                                                     const std::string& consumer, bool initial_active) {
  gpiod_line* line = get_line(chip, config.offset);
  const int flags = config.active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
  // The value is set by the request itself, so the line never shows anything but its safe default.
  if (::gpiod_line_request_output_flags(line, consumer.c_str(), flags, initial_active ? 1 : 0) < 0) {
    throw_errno("request " + describe_line(chip, config.offset) + " as an output for " + consumer);
  }
  return std::unique_ptr<LinuxGpioLine>(new LinuxGpioLine(line));
}

std::unique_ptr<LinuxGpioLine> LinuxGpioLine::edge_input(LinuxGpioChip& chip, const gpio::LineConfig& config,
                                                         const std::string& consumer, bool pull_up) {
  gpiod_line* line = get_line(chip, config.offset);
  int flags = config.active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
  if (pull_up) flags |= GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_UP;
  if (::gpiod_line_request_both_edges_events_flags(line, consumer.c_str(), flags) < 0) {
    throw_errno("request edge events on " + describe_line(chip, config.offset) + " for " + consumer);
  }
  const int fd = ::gpiod_line_event_get_fd(line);
  if (fd < 0 || ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK) < 0) {
    ::gpiod_line_release(line);
    throw_errno("non-blocking event fd of " + describe_line(chip, config.offset));
  }
  return std::unique_ptr<LinuxGpioLine>(new LinuxGpioLine(line));
}

LinuxGpioLine::~LinuxGpioLine() { ::gpiod_line_release(line_); }

IoStatus LinuxGpioLine::set_value(bool active) noexcept {
  return ::gpiod_line_set_value(line_, active ? 1 : 0) < 0 ? socket_status_from_errno(errno) : IoStatus::ok;
}

IoResult<bool> LinuxGpioLine::get_value() noexcept {
  const int value = ::gpiod_line_get_value(line_);
  if (value < 0) return {socket_status_from_errno(errno), true};
  return {IoStatus::ok, value == 1};
}

IoResult<std::uint32_t> LinuxGpioLine::drain_edge_events() noexcept {
  const int fd = ::gpiod_line_event_get_fd(line_);
  if (fd < 0) return {IoStatus::invalid, 0};
  std::uint32_t count = 0;
  gpiod_line_event event{};
  while (count < kMaxEventsPerDrain) {
    if (::gpiod_line_event_read_fd(fd, &event) < 0) {
      if (errno == EAGAIN) break;
      return {socket_status_from_errno(errno), count};
    }
    ++count;
  }
  return {IoStatus::ok, count};
}

}  // namespace rispa::drivers::linux_backend

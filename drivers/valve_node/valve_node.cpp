#include "drivers/valve_node/valve_node.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace rispa::drivers::valve_node {

namespace {
// Bounds the work of one poll() if the bus floods us; the rest waits for the next period.
constexpr int kMaxFramesPerPoll = 64;

ValveNodeConfig checked(ValveNodeConfig config) {
  if (auto error = config.validate()) throw std::invalid_argument(*error);
  return config;
}
}  // namespace

ValveNode::ValveNode(ValveNodeConfig config, CanSocket& socket)
    : config_(checked(std::move(config))),
      socket_(&socket),
      health_(config_.recovery_periods),
      setpoint_history_(config_.stuck_open_window_periods) {
  published_status_.set(LinkStatus::not_started);
}

IoStatus ValveNode::start(std::chrono::nanoseconds now) noexcept {
  started_ = true;
  start_time_ = now;
  nmt_starts_.increment();
  return send(nmt_frame(NmtCommand::start, config_.node_id));
}

IoStatus ValveNode::stop() noexcept {
  started_ = false;
  link_status_ = LinkStatus::not_started;
  published_status_.set(link_status_);
  return send(nmt_frame(NmtCommand::stop, config_.node_id));
}

void ValveNode::store_feedback(std::size_t pdo, const std::array<std::uint16_t, kChannelsPerPdo>& raw,
                               std::chrono::nanoseconds now) noexcept {
  for (std::size_t i = 0; i < kChannelsPerPdo; ++i) {
    const std::size_t ch = pdo * kChannelsPerPdo + i;
    if (ch >= config_.channel_count) break;
    channels_[ch].measured_kpa = decode_pressure(raw[i], config_.full_scale_kpa);
    channels_[ch].feedback_seen = true;
    channels_[ch].feedback_time = now;
  }
}

void ValveNode::handle(const CanFrame& frame, std::chrono::nanoseconds now) noexcept {
  frames_received_.increment();
  const FrameKind kind = classify(frame, config_.node_id);
  switch (kind) {
    case FrameKind::error: {
      error_frames_.increment();
      const ControllerEvents e = decode_error_frame(frame);
      if (e.bus_off && !bus_off_) bus_offs_.increment();
      if (e.bus_off) bus_off_ = true;
      if (e.restarted) {
        bus_off_ = false;
        error_passive_ = false;  // a restarted controller is error active
      }
      if (e.error_passive && !error_passive_) error_passives_.increment();
      if (e.error_passive) error_passive_ = true;
      // A controller-state report describes the whole state (linux can_change_state(), mcp251x):
      // warning or active without passive means the counters fell below 128 again, and any such
      // report means the controller is on the bus, so no longer bus-off (controllers that recover
      // by themselves send no "restarted" frame). Going back from passive to warning sends only
      // the warning bits, never CAN_ERR_CRTL_ACTIVE.
      if ((e.warning || e.error_active) && !e.error_passive) error_passive_ = false;
      if ((e.warning || e.error_active || e.error_passive) && !e.bus_off) bus_off_ = false;
      break;
    }
    case FrameKind::heartbeat:
      if (const auto state = decode_heartbeat(frame)) {
        heartbeats_.increment();
        heartbeat_seen_ = true;
        last_heartbeat_ = now;
        node_state_ = *state;
        // Boot-up after a reset, pre-operational, or stopped by someone else: start it again.
        if (started_ && *state != NmtState::operational) {
          nmt_starts_.increment();
          (void)send(nmt_frame(NmtCommand::start, config_.node_id));
        }
      }
      break;
    case FrameKind::tpdo1:
    case FrameKind::tpdo2:
      if (const auto raw = decode_pdo(frame)) store_feedback(kind == FrameKind::tpdo1 ? 0 : 1, *raw, now);
      break;
    case FrameKind::emcy:
      if (const auto emcy = decode_emcy(frame)) {
        emcys_.increment();
        last_emcy_code_.set(emcy->error_code);
        emergency_ = emcy->error_code != 0;  // 0x0000: the node's "error reset / no error"
      }
      break;
    default:
      break;
  }
}

void ValveNode::update_channels(std::chrono::nanoseconds now) noexcept {
  const auto timeout = std::chrono::milliseconds(config_.feedback_timeout_ms);
  for (std::size_t ch = 0; ch < config_.channel_count; ++ch) {
    Channel& c = channels_[ch];
    ChannelStatus status = ChannelStatus::ok;
    if (!c.feedback_seen || now - c.feedback_time > timeout) {
      status = ChannelStatus::no_feedback;
    } else {
      double highest = 0.0;
      for (std::size_t i = 0; i < history_filled_; ++i) highest = std::max(highest, setpoint_history_[i][ch]);
      if (c.measured_kpa > highest + config_.stuck_open_margin_kpa) status = ChannelStatus::stuck_open;
    }
    if (status == ChannelStatus::stuck_open && c.status != ChannelStatus::stuck_open)
      stuck_open_events_.increment();
    c.status = status;
  }
}

LinkStatus ValveNode::current_fault(std::chrono::nanoseconds now) const noexcept {
  if (bus_off_) return LinkStatus::bus_off;
  if (error_passive_) return LinkStatus::error_passive;
  const auto reference = heartbeat_seen_ ? last_heartbeat_ : start_time_;
  if (now - reference > std::chrono::milliseconds(config_.heartbeat_timeout_ms))
    return LinkStatus::heartbeat_lost;
  if (!heartbeat_seen_ || node_state_ != NmtState::operational) return LinkStatus::not_operational;
  if (emergency_) return LinkStatus::emergency;
  if (io_error_last_write_) return LinkStatus::io_error;
  if (missed_last_write_) return LinkStatus::missed_actuation;
  return LinkStatus::ok;
}

LinkStatus ValveNode::poll(std::chrono::nanoseconds now) noexcept {
  polls_.increment();
  CanFrame frame;
  for (int i = 0; i < kMaxFramesPerPoll && socket_->receive(frame) == IoStatus::ok; ++i) handle(frame, now);
  update_channels(now);
  if (!started_) {
    link_status_ = LinkStatus::not_started;
  } else {
    const LinkStatus fault = current_fault(now);
    if (fault == LinkStatus::heartbeat_lost && link_status_ != LinkStatus::heartbeat_lost)
      heartbeat_timeouts_.increment();
    if (fault == LinkStatus::ok) {
      link_status_ = health_.update(true) ? LinkStatus::ok : LinkStatus::recovering;
    } else {
      health_.update(false);
      link_status_ = fault;
    }
  }
  missed_last_write_ = false;
  io_error_last_write_ = false;
  published_status_.set(link_status_);
  return link_status_;
}

WriteStatus ValveNode::write_setpoints(std::span<const double> pressure_kpa,
                                       std::chrono::nanoseconds now) noexcept {
  // A gap longer than the node's RPDO timeout means it vented in between (a late or skipped cycle).
  if (written_ && now - last_write_ > std::chrono::milliseconds(config_.node_rpdo_timeout_ms))
    late_writes_.increment();
  written_ = true;
  last_write_ = now;
  std::array<std::uint16_t, kMaxChannels> raw{};  // unused channels stay 0: vented
  std::array<double, kMaxChannels>& history = setpoint_history_[history_next_];
  history.fill(0.0);
  for (std::size_t ch = 0; ch < config_.channel_count && ch < pressure_kpa.size(); ++ch) {
    raw[ch] = encode_pressure(pressure_kpa[ch], config_.full_scale_kpa);
    history[ch] = decode_pressure(raw[ch], config_.full_scale_kpa);
  }
  history_next_ = (history_next_ + 1) % setpoint_history_.size();
  history_filled_ = std::min(history_filled_ + 1, setpoint_history_.size());

  bool missed = false;
  bool failed = false;
  const std::size_t pdos = (config_.channel_count + kChannelsPerPdo - 1) / kChannelsPerPdo;
  for (std::size_t pdo = 0; pdo < pdos; ++pdo) {
    const std::span<const std::uint16_t, kChannelsPerPdo> values(raw.data() + pdo * kChannelsPerPdo,
                                                                 kChannelsPerPdo);
    const IoStatus status = send(rpdo_frame(pdo, config_.node_id, values));
    if (status == IoStatus::ok) {
      rpdos_sent_.increment();
    } else if (status == IoStatus::no_buffer || status == IoStatus::would_block) {
      missed = true;
    } else {
      failed = true;
    }
  }
  if (missed) {
    missed_actuations_.increment();
    missed_last_write_ = true;
  }
  if (failed) {
    write_errors_.increment();
    io_error_last_write_ = true;
  }
  return failed ? WriteStatus::error : missed ? WriteStatus::missed : WriteStatus::ok;
}

IoStatus ValveNode::send(const CanFrame& frame) noexcept {
  const IoStatus status = socket_->send(frame);
  if (status == IoStatus::no_buffer) tx_enobufs_.increment();
  return status;
}

PressureFeedback ValveNode::feedback(std::size_t channel) const noexcept {
  if (channel >= config_.channel_count) return {};
  return {channels_[channel].measured_kpa, channels_[channel].status};
}

std::string ValveNode::status() const {
  std::ostringstream out;
  std::array<char, 8> id{};
  std::snprintf(id.data(), id.size(), "0x%02x", unsigned{config_.node_id});
  out << "valve node " << id.data() << " on " << config_.interface << ": "
      << to_string(published_status_.get()) << ", last EMCY 0x" << std::hex << last_emcy_code_.get()
      << std::dec << ", polls " << polls_.get() << ", frames received " << frames_received_.get()
      << ", RPDOs sent " << rpdos_sent_.get() << ", missed actuations " << missed_actuations_.get()
      << ", write errors " << write_errors_.get() << ", sends dropped by a full transmit queue (ENOBUFS) "
      << tx_enobufs_.get() << ", heartbeats " << heartbeats_.get() << ", heartbeat timeouts "
      << heartbeat_timeouts_.get() << ", NMT starts " << nmt_starts_.get() << ", EMCYs " << emcys_.get()
      << ", bus-off " << bus_offs_.get() << ", error-passive " << error_passives_.get() << ", error frames "
      << error_frames_.get() << ", stuck-open events " << stuck_open_events_.get()
      << ", writes later than the node's RPDO timeout " << late_writes_.get();
  return out.str();
}

}  // namespace rispa::drivers::valve_node

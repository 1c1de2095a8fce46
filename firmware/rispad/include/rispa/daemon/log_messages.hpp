#pragma once
// The control thread's log messages: static LogMessage objects (the log channel keeps pointers),
// one per state entered and one per fault, so no text is formatted on the control thread.

#include "rispa/daemon/fault.hpp"
#include "rispa/daemon/state_machine.hpp"
#include "rispa/service/log_channel.hpp"

namespace rispa::daemon::messages {

const service::LogMessage& entered(State state) noexcept;
// "fault <name>: safe state, all channels vented" with hcs (1-based, 0: none) and value.
const service::LogMessage& fault(Fault fault) noexcept;

inline constexpr service::LogMessage kOverrun{service::Severity::warning,
                                              "control cycle overran its period",
                                              {"latency_us", "exec_us", "period_us", nullptr},
                                              true};
inline constexpr service::LogMessage kMissed{
    service::Severity::warning, "missed periods skipped", {"missed", nullptr, nullptr, nullptr}, true};
inline constexpr service::LogMessage kTelemetryDrop{service::Severity::warning,
                                                    "telemetry queue full, record dropped",
                                                    {"dropped", nullptr, nullptr, nullptr},
                                                    true};
inline constexpr service::LogMessage kArmRefused{service::Severity::warning,
                                                 "arm refused by the controller",
                                                 {"status", nullptr, nullptr, nullptr},
                                                 false};
inline constexpr service::LogMessage kProgramSwitched{
    service::Severity::info, "program switched", {"type", "t_s", nullptr, nullptr}, false};
inline constexpr service::LogMessage kProgramEnded{
    service::Severity::info, "program ended", {"t_s", "hold", nullptr, nullptr}, false};
inline constexpr service::LogMessage kSelfTestWaiting{service::Severity::warning,
                                                      "self-test failed: devices not healthy",
                                                      {"unhealthy_mask", nullptr, nullptr, nullptr},
                                                      false};

inline constexpr service::LogMessage kSaturated{
    service::Severity::warning,
    "HCS at its pressure limit for [limits] saturation_warn_s: its reference may be out of reach",
    {"hcs", "p_max_kpa", "saturated_for_s", "t_s"},
    false};

// Builds the tables (call once before the control thread starts, so that no static
// initialisation happens on it).
void prepare() noexcept;

}  // namespace rispa::daemon::messages

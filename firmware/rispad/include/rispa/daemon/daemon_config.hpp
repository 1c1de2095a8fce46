#pragma once
// The daemon's own configuration sections, as plain values. section_parsers.cpp reads each section and
// daemon_sections_loader.cpp checks them together; the [model], [plant] and [controller] sections belong
// to model/ and control/ and are held by Configuration (configuration.hpp) next to these. The [[sensor]],
// [valve_node] and [gpio] sections are read straight into the drivers' own configuration structs: their
// defaults are the drivers'.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "drivers/gpio/config.hpp"
#include "drivers/valve_node/config.hpp"
#include "drivers/vcnl4040/config.hpp"

namespace rispa::daemon {

// ---- Bounds that keep every safety function able to act (firmware/rispad/README.md "Configuration") ----
// Each is a limit a value that passes the plain range check could still defeat; the reasons come from the
// valve node, regulator and sensor facts of drivers/README.md and model/README.md.

// The valve node vents after 100 ms without an RPDO: a period of at most half that survives one late cycle.
inline constexpr double kMaxPeriodMs = 50.0;
// The envelope guard's window (persistence_periods x period) ends within the node's own 100 ms RPDO timeout:
// a pressure or a position out of the envelope vents no later than a dead controller would.
inline constexpr double kMaxGuardWindowMs = 100.0;
// The stroke guard sits at most a quarter of the model's stroke past it (5 mm for 20 mm), and the upper limit
// no nearer than the stroke itself (a program may go there). Wider, a run-away HCS is not caught.
inline constexpr double kStrokeGuardMarginFraction = 0.25;
// The node beats every 100 ms: a timeout of at least 1.5 beats (one late beat is not a fault), at most 10
// beats (a dead node is noticed within 1 s).
inline constexpr int kMinHeartbeatTimeoutMs = 150;
inline constexpr int kMaxHeartbeatTimeoutMs = 1000;
// Pressure feedback comes every period; one older than the node's 100 ms RPDO timeout could hide an
// over-pressure from the guard. At least two periods (one late TPDO is not a fault).
inline constexpr int kMaxFeedbackTimeoutMs = 100;
// The node's own RPDO timeout (it vents after this long without a set-point; 100 ms on ours) is a fact of the
// node's firmware that the late-write counter compares against: at most 1 s, as a node waiting longer keeps a
// dead controller's last pressures for that long.
inline constexpr int kMaxNodeRpdoTimeoutMs = 1000;
// Stuck-open margin: above the regulator's error and the set-point's DAC step (well under 0.5 kPa on a
// 100 kPa node), at most a quarter of the smallest p_max (a valve stuck open while vented is flagged before
// it reaches a quarter of the working range; p_trip only catches it at the top).
inline constexpr double kMinStuckOpenMarginKpa = 0.5;
inline constexpr double kMaxStuckOpenMarginFraction = 0.25;
// Stuck-open window: at least two regulator lags (~50 ms each), so a falling set-point is not taken for a
// stuck valve; at most 1 s, so a stuck valve is flagged within it.
inline constexpr double kMinStuckOpenWindowMs = 100.0;
inline constexpr double kMaxStuckOpenWindowMs = 1000.0;
// A stuck sensor (same PS_DATA every period): 0 would switch the check off, a few periods flag a healthy
// sensor whose noise is around one count; at most 2 s, as a frozen position hides the ring from the
// controller and from the stroke guard.
inline constexpr int kMinStuckPeriods = 10;
inline constexpr double kMaxStuckWindowMs = 2000.0;
// Below the unit's TimeoutStartSec=30, so rispad reports a failed self-test itself instead of being killed.
inline constexpr double kMaxSelfTestTimeoutS = 20.0;
// One request line: a program or a stream request is well under 1 kB; 16 clients x 1 MiB stay small.
inline constexpr int64_t kMaxRequestBytes = int64_t{1} << 20;

enum class Backend { linux_drivers, simulation };
enum class RtFailurePolicy { refuse, degrade };

struct LoopConfig {
  int64_t period_ns = 20'000'000;  // 50 Hz
  double duration_s = 0.0;         // 0: run until stopped
  bool virtual_time = false;
};

struct RtConfig {
  int priority = 80;  // SCHED_FIFO priority of the control thread
  int cpu = -1;       // CPU affinity of the control thread, -1: none
  bool lock_memory = true;
  int64_t prefault_stack_bytes = int64_t{256} * 1024;
  RtFailurePolicy on_failure = RtFailurePolicy::refuse;
};

struct LimitsConfig {
  std::vector<double> p_max_kpa;  // per channel saturation, 0 <= p <= p_max
  double rate_limit_kpa_per_s = 1500.0;
  double p_trip_kpa = 55.0;     // measured pressure above this ...
  double stroke_min_mm = -3.0;  // ... or a position outside [stroke_min, stroke_max] ...
  double stroke_max_mm = 23.0;
  int persistence_periods = 3;       // ... for this many consecutive periods trips the guard
  double self_test_timeout_s = 2.0;  // sensors and valve node must be healthy within this after start
  double saturation_warn_s = 5.0;    // a channel at its pressure limit this long is logged once (0: never)
  double saturation_fault_s = 0.0;   // ... this long is the pressure_saturated fault (0: never)
};

struct TelemetryConfig {
  std::string file;       // CSV path, empty: none (overridden by --telemetry)
  int every = 1;          // one row every N periods (the summary still sums every period)
  int rotate_mib = 0;     // a new file once this one holds this many MiB (0: never)
  double rotate_s = 0.0;  // a new file every rotate_s of loop time (0: never)
  bool zstd = false;      // compress = "zstd": a zstd stream (zstdcat reads it)
};

struct SocketConfig {
  std::string path = "/run/rispa/rispad.sock";
  int mode = 0660;
  int64_t max_request_bytes = 65536;
  int idle_timeout_s = 60;  // a client that sends nothing and takes no reply for this long is closed
};

// rest and hold exist only as protocol phases (protocol.hpp), never as [program] or `rispactl program`.
// identify: the open-loop excitation of model identification (identification_run.hpp), no controller.
enum class ProgramKind { none, regulation, peristalsis, preset, trajectory, stream, rest, hold, identify };
enum class ProgramEnd { hold, idle };

struct ProgramSpec {
  ProgramKind kind = ProgramKind::none;
  ProgramEnd on_end = ProgramEnd::hold;
  double duration_s = 0.0;  // 0: regulation ends at time_s, the others run until stopped
  // regulation
  std::vector<double> target_mm;
  double time_s = 3.0;
  bool paced = false;  // shape = "paced": the contraction takes time_s (min-jerk path), not "there by time_s"
  // peristalsis
  double frequency_hz = 0.05;
  double amplitude_mm = 15.0;
  // Given instead of amplitude_mm: the wave's peak (offset + amplitude) closes this percentage of the ring's
  // inner radius a0 (peristalsis_amplitude_mm() resolves it against the model); unset otherwise.
  std::optional<double> occlusion_pct;
  double offset_mm = 0.0;
  bool symmetric = false;  // every HCS together instead of a wave travelling round the ring
  double ramp_s = 0.0;     // amplitude envelope rising from 0 (start from rest)
  // preset
  std::string preset;
  // trajectory
  std::string trajectory_file;
  // identify: the HCS excited (1-based), 0 for every HCS in turn (HCS i in phase i)
  std::size_t identify_hcs = 0;
};

struct ProgramConfig {
  ProgramSpec spec;
  bool arm_at_start = false;  // arm as soon as self-test passes (unattended simulation runs)
  int trajectory_max_mib =
      256;  // a trajectory file (at start or from the socket) larger than this is refused
};

struct ProtocolConfig {
  std::string file;  // a protocol file (protocol.hpp) run instead of [program]'s program, "": none
};

struct DaemonSections {
  Backend backend = Backend::simulation;
  LoopConfig loop;
  RtConfig rt;
  std::vector<drivers::vcnl4040::SensorConfig> sensors;  // [[sensor]] k (1-based) is named "hcs<k>"
  drivers::valve_node::ValveNodeConfig valve_node;       // channel_count: one output per [[sensor]]
  drivers::gpio::GpioConfig gpio;
  LimitsConfig limits;
  TelemetryConfig telemetry;
  SocketConfig socket;
  ProgramConfig program;
  ProtocolConfig protocol;
};

[[nodiscard]] const char* to_string(ProgramKind kind) noexcept;
[[nodiscard]] const char* to_string(Backend backend) noexcept;

}  // namespace rispa::daemon

#pragma once
// One period of telemetry, copied by value through the lock-free ring to the writer thread, and
// its CSV format (columns documented in README.md).

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "drivers/hal/can.hpp"
#include "rispa/daemon/configuration.hpp"
#include "rispa/daemon/fault.hpp"
#include "rispa/daemon/state_machine.hpp"
#include "rispa/service/telemetry_writer.hpp"

namespace rispa::daemon {

struct TelemetryRecord {
  double t_s = 0.0;          // since the loop started (virtual or real)
  double program_t_s = 0.0;  // since the current program started (0 when none runs)
  State state = State::boot;
  bool valve_enable = false;
  FaultMask faults = 0;
  std::array<double, kMaxHcs> reference_mm{};  // what the controller tracks (the plan's reference)
  std::array<double, kMaxHcs> requested_mm{};  // the program's reference (a regulation in T: its smooth path)
  std::array<double, kMaxHcs> measured_mm{};
  std::array<double, kMaxHcs> estimate_mm{};
  std::array<double, kMaxHcs> true_mm{};       // simulated plant only
  std::array<double, kMaxHcs> command_kpa{};   // written to the valve node (after guard and limits)
  std::array<double, kMaxHcs> pressure_kpa{};  // valve node feedback
  std::array<double, kMaxHcs> saturated_s{};   // at the pressure limit since start
  int64_t latency_ns = 0;
  int64_t exec_ns = 0;
  uint64_t missed_periods = 0;
  drivers::CanBusState can_state = drivers::CanBusState::unknown;  // the last reading (CanBusWatch, 1 s)
  uint16_t can_tx_errors = 0;
  uint16_t can_rx_errors = 0;
  uint64_t can_tx_enobufs = 0;  // since start
  uint16_t phase = 0;           // protocol phase (1-based), 0: none
  uint64_t marker = 0;          // sequence number of the latest `rispactl mark` (its text: MarkerBook)
};

// 2048 rows = 41 s at 50 Hz: rides out an SD card's write stalls (seconds) while keeping the ring, locked
// in memory like everything else, at 1.1 MB (8192 rows took 4.4 MB, a fifth of rispad's resident set).
inline constexpr std::size_t kTelemetryCapacity = 2048;
using TelemetryWriter = service::TelemetryWriter<TelemetryRecord, kTelemetryCapacity>;

class MarkerBook;
class TelemetrySummary;

// What the writer thread adds to the records: marker texts and the per-phase summary (both optional; the
// summary sees every record, also those decimation leaves out of the file).
struct TelemetryExtras {
  MarkerBook* markers = nullptr;
  TelemetrySummary* summary = nullptr;
};

// Columns:
// t,state,ref1..N,ref_requested1..N,meas1..N,est1..N,[true1..N,]cmd1..N,p1..N,sat1..N,faults,valve_enable,
// latency_us,exec_us,missed,can_state,can_tec,can_rec,can_enobufs,program_t,phase,marker.
service::CsvFormat<TelemetryRecord> telemetry_csv_format(std::size_t hcs_count, bool with_truth,
                                                         TelemetryExtras extras = {});

// The same with the file's settings from [telemetry] (every, rotation, compression) and the header's
// comment lines (telemetry_header.hpp).
service::CsvFormat<TelemetryRecord> telemetry_file_format(const Configuration& configuration, bool with_truth,
                                                          TelemetryExtras extras, std::string preamble);

}  // namespace rispa::daemon

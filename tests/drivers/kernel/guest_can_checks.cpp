// The SocketCAN backend and the valve-node driver on vcan0 against valve_node_peer, a separate
// process playing the node (boot-up, heartbeat, NMT, RPDO -> TPDO, RPDO timeout). A third socket
// sniffs the bus like candump and sends the peer its harness commands (id 0x7F0).
#include <net/if.h>
#include <signal.h>
#include <spawn.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "drivers/hal/status.hpp"
#include "drivers/linux/linux_can_monitor.hpp"
#include "drivers/linux/linux_can_socket.hpp"
#include "drivers/valve_node/protocol.hpp"
#include "drivers/valve_node/valve_node.hpp"
#include "guest_environment.hpp"

using namespace rispa::drivers;
using namespace std::chrono_literals;
namespace vn = rispa::drivers::valve_node;
using Clock = std::chrono::steady_clock;

extern char** environ;

namespace {
constexpr std::uint8_t kNode = 0x10;
constexpr std::uint32_t kHarnessId = 0x7F0;
constexpr auto kPeriod = 20ms;  // the 50 Hz loop
constexpr double kLsbKpa = 100.0 / 65535.0;

std::chrono::nanoseconds now() { return Clock::now().time_since_epoch(); }

// valve_node_peer is built next to this executable (and copied next to it into the guest).
std::string peer_path() {
  return (std::filesystem::read_symlink("/proc/self/exe").parent_path() / "valve_node_peer").string();
}

class PeerProcess {
 public:
  PeerProcess() {
    std::string path = peer_path();
    REQUIRE(std::filesystem::exists(path));
    std::string interface = rispa::kernel_checks::can_interface();
    char* argv[] = {path.data(), interface.data(), nullptr};
    REQUIRE(::posix_spawn(&pid_, path.c_str(), nullptr, nullptr, argv, environ) == 0);
  }
  ~PeerProcess() {
    ::kill(pid_, SIGTERM);
    int status = 0;
    ::waitpid(pid_, &status, 0);
  }
  PeerProcess(const PeerProcess&) = delete;
  PeerProcess& operator=(const PeerProcess&) = delete;

 private:
  pid_t pid_ = 0;
};

CanFrame harness_command(char command, std::uint16_t code = 0, std::uint8_t error_register = 0) {
  CanFrame f;
  f.id = kHarnessId;
  f.length = 4;
  f.data[0] = static_cast<std::uint8_t>(command);
  f.data[1] = static_cast<std::uint8_t>(code & 0xFFU);
  f.data[2] = static_cast<std::uint8_t>(code >> 8U);
  f.data[3] = error_register;
  return f;
}

std::uint64_t counter_in_status(const std::string& status, const std::string& name) {
  const auto at = status.find(name + " ");
  REQUIRE(at != std::string::npos);
  return std::stoull(status.substr(at + name.size() + 1));
}

bool heartbeat_with_state(const CanFrame& f, std::uint8_t state) {
  return f.id == 0x700U + kNode && f.length == 1 && f.data[0] == state;
}

// The driver as rispad uses it (its own filtered socket), the peer, and a sniffer that sees
// everything. The sockets exist before the peer starts, so its boot-up message is seen.
struct Rig {
  const can_filter all{0, 0};
  linux_backend::LinuxCanSocket sniffer{rispa::kernel_checks::can_interface(), std::span(&all, 1), 0};
  std::array<can_filter, vn::kReceiveFilterCount> filters = vn::receive_filters(kNode);
  linux_backend::LinuxCanSocket driver_socket{rispa::kernel_checks::can_interface(), filters, vn::kErrorMask};
  vn::ValveNode node{config(), driver_socket};
  PeerProcess peer;
  std::array<double, 5> setpoints_kpa{};

  static vn::ValveNodeConfig config() {
    vn::ValveNodeConfig c;
    c.interface = rispa::kernel_checks::can_interface();
    c.node_id = kNode;
    c.recovery_periods = 3;
    return c;
  }

  // The next frame on the bus that matches, within the timeout.
  std::optional<CanFrame> sniff(const std::function<bool(const CanFrame&)>& match,
                                std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    CanFrame f;
    while (Clock::now() < deadline) {
      if (sniffer.receive(f) == IoStatus::ok) {
        if (match(f)) return f;
      } else {
        std::this_thread::sleep_for(1ms);
      }
    }
    return std::nullopt;
  }
  std::optional<CanFrame> sniff_id(std::uint32_t id, std::chrono::milliseconds timeout) {
    return sniff([id](const CanFrame& f) { return f.id == id; }, timeout);
  }
  // Everything the sniffer has queued, and what arrives within the window.
  std::vector<CanFrame> capture(std::chrono::milliseconds window) {
    std::vector<CanFrame> frames;
    const auto deadline = Clock::now() + window;
    CanFrame f;
    for (;;) {
      if (sniffer.receive(f) == IoStatus::ok) {
        frames.push_back(f);
      } else if (Clock::now() >= deadline) {
        return frames;
      } else {
        std::this_thread::sleep_for(1ms);
      }
    }
  }

  // One loop period: poll, then the set-points, as the firmware's read -> update -> write cycle.
  LinkStatus cycle() {
    const LinkStatus status = node.poll(now());
    REQUIRE(node.write_setpoints(setpoints_kpa, now()) == WriteStatus::ok);
    std::this_thread::sleep_for(kPeriod);
    return status;
  }
  // Cycles until the link reports `wanted`: the time of the poll that reported it, or nullopt.
  std::optional<Clock::time_point> cycle_until(LinkStatus wanted, std::chrono::milliseconds timeout) {
    const auto start = Clock::now();
    while (Clock::now() - start < timeout) {
      const auto polled = Clock::now();
      if (cycle() == wanted) return polled;
    }
    return std::nullopt;
  }
  // `periods` loop periods with the current set-points, then everything on the bus since just before them.
  std::vector<CanFrame> cycles_then_capture(int periods) {
    (void)capture(0ms);
    for (int i = 0; i < periods; ++i) (void)cycle();
    return capture(30ms);
  }

  void bring_up() {
    REQUIRE(sniff([](const CanFrame& f) { return heartbeat_with_state(f, 0x00); }, 3000ms));  // boot-up
    REQUIRE(node.start(now()) == IoStatus::ok);
    const auto up = cycle_until(LinkStatus::ok, 3000ms);
    INFO(node.status());
    REQUIRE(up);
  }
};

// The newest frame with that id: after several periods with the same set-points it reflects them even if
// the first period's answer was late.
std::optional<CanFrame> last_with_id(const std::vector<CanFrame>& frames, std::uint32_t id) {
  for (auto f = frames.rbegin(); f != frames.rend(); ++f) {
    if (f->id == id) return *f;
  }
  return std::nullopt;
}

void check_data(const std::optional<CanFrame>& f, std::uint8_t length, std::array<std::uint8_t, 8> data) {
  REQUIRE(f);
  CHECK(int{f->length} == int{length});
  for (std::size_t i = 0; i < length; ++i) {
    INFO("frame 0x" << std::hex << f->id << " byte " << std::dec << i);
    CHECK(int{f->data[i]} == int{data[i]});
  }
}
}  // namespace

TEST_CASE("can: NMT start brings the booted node to operational and NMT stop stops it") {
  rispa::kernel_checks::require_can();
  Rig rig;
  REQUIRE(rig.sniff([](const CanFrame& f) { return heartbeat_with_state(f, 0x00); }, 3000ms));  // boot-up
  CHECK(rig.node.poll(now()) == LinkStatus::not_started);
  REQUIRE(rig.node.start(now()) == IoStatus::ok);
  check_data(rig.sniff_id(0x000, 1000ms), 2, {0x01, kNode});  // only the driver sends NMT
  const auto up = rig.cycle_until(LinkStatus::ok, 3000ms);
  INFO(rig.node.status());
  REQUIRE(up);
  (void)rig.capture(0ms);  // older heartbeats may still say pre-operational
  CHECK(rig.sniff([](const CanFrame& f) { return heartbeat_with_state(f, 0x05); }, 500ms));
  REQUIRE(rig.node.stop() == IoStatus::ok);
  check_data(rig.sniff_id(0x000, 500ms), 2, {0x02, kNode});
  CHECK(rig.sniff([](const CanFrame& f) { return heartbeat_with_state(f, 0x04); }, 500ms));  // stopped
}

TEST_CASE("can: RPDO set-points go out little-endian on 0x210 and 0x310 scaled 0..65535 over 100 kPa") {
  rispa::kernel_checks::require_can();
  Rig rig;
  rig.bring_up();
  // Expected bytes worked by hand: round(p / 100 * 65535), clamped, NaN vents.
  rig.setpoints_kpa = {25.0, 0.0, 100.0, -5.0, 50.0};  // 0x4000, 0, 0xFFFF, 0 | 0x8000
  auto frames = rig.cycles_then_capture(3);
  check_data(last_with_id(frames, 0x210), 8, {0x00, 0x40, 0x00, 0x00, 0xFF, 0xFF, 0x00, 0x00});
  check_data(last_with_id(frames, 0x310), 8, {0x00, 0x80, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00});
  // 12.3456 -> 8091 = 0x1F9B, NaN -> 0, 150 -> 0xFFFF, 99.999 -> 65534 = 0xFFFE | 0.0008 -> 1
  rig.setpoints_kpa = {12.3456, std::numeric_limits<double>::quiet_NaN(), 150.0, 99.999, 0.0008};
  frames = rig.cycles_then_capture(3);
  check_data(last_with_id(frames, 0x210), 8, {0x9B, 0x1F, 0x00, 0x00, 0xFF, 0xFF, 0xFE, 0xFF});
  check_data(last_with_id(frames, 0x310), 8, {0x01, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00});
  // The node took them as its outputs: it reports them back as its measured pressures.
  check_data(last_with_id(frames, 0x190), 8, {0x9B, 0x1F, 0x00, 0x00, 0xFF, 0xFF, 0xFE, 0xFF});
  check_data(last_with_id(frames, 0x290), 8, {0x01, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00});
}

TEST_CASE(
    "can: feedback words from the node decode exactly (0xFFFF is 100 kPa; 0x8000 and 0x0001 their share)") {
  rispa::kernel_checks::require_can();
  Rig rig;
  rig.bring_up();
  // No more set-points: the node's echoes stop (it vents once after 100 ms), then it sends chosen words.
  std::this_thread::sleep_for(200ms);
  (void)rig.node.poll(now());
  (void)rig.capture(0ms);
  CanFrame words = harness_command('F');
  words.length = 7;
  words.data = {'F', 0xFF, 0xFF, 0x00, 0x80, 0x01, 0x00, 0x00};
  REQUIRE(rig.sniffer.send(words) == IoStatus::ok);
  check_data(rig.sniff_id(0x190, 1000ms), 8, {0xFF, 0xFF, 0x00, 0x80, 0x01, 0x00, 0x00, 0x00});
  (void)rig.node.poll(now());
  CHECK(rig.node.feedback(0).pressure_kpa == Approx(100.0).margin(1e-9));
  CHECK(rig.node.feedback(1).pressure_kpa == Approx(32768.0 * 100.0 / 65535.0).margin(1e-9));
  CHECK(rig.node.feedback(2).pressure_kpa == Approx(100.0 / 65535.0).margin(1e-12));
  CHECK(rig.node.feedback(3).pressure_kpa == 0.0);
  // 100 kPa measured while 0 was commanded: the driver reports that valve stuck open, the one at 50 kPa
  // too; 0.0015 kPa is within the margin.
  CHECK(rig.node.feedback(0).status == ChannelStatus::stuck_open);
  CHECK(rig.node.feedback(1).status == ChannelStatus::stuck_open);
  CHECK(rig.node.feedback(2).status == ChannelStatus::ok);
}

TEST_CASE("can: feedback TPDO1 and TPDO2 are read per channel and the node vents without RPDOs") {
  rispa::kernel_checks::require_can();
  Rig rig;
  rig.bring_up();
  rig.setpoints_kpa = {10.0, 20.0, 30.0, 40.0, 50.0};
  for (int i = 0; i < 5; ++i) (void)rig.cycle();
  CHECK(rig.node.poll(now()) == LinkStatus::ok);
  for (std::size_t ch = 0; ch < 5; ++ch) {
    INFO("channel " << ch + 1);
    CHECK(rig.node.feedback(ch).pressure_kpa == Approx(rig.setpoints_kpa[ch]).margin(kLsbKpa));
    CHECK(rig.node.feedback(ch).status == ChannelStatus::ok);
  }
  // No RPDO for more than 100 ms: the node vents and reports 0 kPa, then its TPDOs stop, so the
  // driver's feedback ages out; the late write is counted.
  bool saw_vented = false;
  const std::uint64_t late_before = rig.node.late_writes();
  const auto start = Clock::now();
  while (Clock::now() - start < 400ms) {
    (void)rig.node.poll(now());
    saw_vented = saw_vented || (rig.node.feedback(0).status == ChannelStatus::ok &&
                                rig.node.feedback(0).pressure_kpa == 0.0);
    std::this_thread::sleep_for(kPeriod);
  }
  CHECK(saw_vented);
  CHECK(rig.node.feedback(4).status == ChannelStatus::no_feedback);
  (void)rig.cycle();
  CHECK(rig.node.late_writes() == late_before + 1);
}

TEST_CASE("can: a heartbeat timeout is detected when the node goes quiet and the link recovers") {
  rispa::kernel_checks::require_can();
  Rig rig;
  rig.bring_up();
  for (int i = 0; i < 10; ++i) CHECK(rig.cycle() == LinkStatus::ok);
  // Silence the node right after one of its beats, so the timeout counts from a known heartbeat.
  (void)rig.capture(0ms);
  REQUIRE(rig.sniff_id(0x710, 500ms));
  const auto last_beat = Clock::now();
  REQUIRE(rig.sniffer.send(harness_command('Q')) == IoStatus::ok);
  const auto lost = rig.cycle_until(LinkStatus::heartbeat_lost, 3000ms);
  REQUIRE(lost);
  // heartbeat_timeout_ms 250 after that beat, reported by the first poll after it (20 ms periods).
  const auto after_ms = std::chrono::duration_cast<std::chrono::milliseconds>(*lost - last_beat).count();
  std::printf("heartbeat loss detected %lld ms after the last beat (timeout 250 ms)\n",
              static_cast<long long>(after_ms));
  std::fflush(stdout);
  CHECK(after_ms >= 240);
  CHECK(after_ms <= 600);
  REQUIRE(rig.sniffer.send(harness_command('R')) == IoStatus::ok);
  REQUIRE(rig.cycle_until(LinkStatus::recovering, 1000ms));
  REQUIRE(rig.cycle_until(LinkStatus::ok, 1000ms));
  CHECK(counter_in_status(rig.node.status(), "heartbeat timeouts") == 1);
}

TEST_CASE("can: an EMCY from the node is reported with its code and cleared by an error reset") {
  rispa::kernel_checks::require_can();
  Rig rig;
  rig.bring_up();
  REQUIRE(rig.sniffer.send(harness_command('E', 0x2310, 0x03)) == IoStatus::ok);  // output current too high
  check_data(rig.sniff_id(0x090, 1000ms), 8, {0x10, 0x23, 0x03, 0, 0, 0, 0, 0});
  REQUIRE(rig.cycle_until(LinkStatus::emergency, 1000ms));
  CHECK(rig.node.last_emcy_code() == 0x2310);
  REQUIRE(rig.sniffer.send(harness_command('E', 0x0000, 0x00)) == IoStatus::ok);  // error reset
  REQUIRE(rig.cycle_until(LinkStatus::ok, 1000ms));
  CHECK(counter_in_status(rig.node.status(), "EMCYs") == 2);
}

TEST_CASE("can: the id filter keeps another node's traffic and unrelated ids out of the driver") {
  rispa::kernel_checks::require_can();
  Rig rig;
  rig.bring_up();
  rig.setpoints_kpa = {30.0, 30.0, 30.0, 30.0, 30.0};
  for (int i = 0; i < 5; ++i) (void)rig.cycle();
  // Silence our node so that everything arriving afterwards is someone else's.
  REQUIRE(rig.sniffer.send(harness_command('Q')) == IoStatus::ok);
  std::this_thread::sleep_for(100ms);
  (void)rig.node.poll(now());
  const std::uint64_t received = counter_in_status(rig.node.status(), "frames received");
  REQUIRE(rig.sniffer.send(harness_command('O')) == IoStatus::ok);
  // They are on the bus (node 0x11 boot-up, EMCY, TPDO1 at full scale, id 0x123) ...
  check_data(rig.sniff_id(0x711, 1000ms), 1, {0x00});
  REQUIRE(rig.sniff_id(0x091, 1000ms));
  check_data(rig.sniff_id(0x191, 1000ms), 8, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF});
  REQUIRE(rig.sniff_id(0x123, 1000ms));
  // (our TPDO1 id as an extended frame and as a remote request: the filter's flag bits)
  REQUIRE(rig.sniff_id(0x190U | CAN_EFF_FLAG, 1000ms));
  REQUIRE(rig.sniff_id(0x190U | CAN_RTR_FLAG, 1000ms));
  // ... and none of them, nor the harness frames on 0x7F0, reached the driver's socket.
  (void)rig.node.poll(now());
  CHECK(counter_in_status(rig.node.status(), "frames received") == received);
  CHECK(rig.node.feedback(0).pressure_kpa == Approx(30.0).margin(kLsbKpa));
  CHECK(rig.node.last_emcy_code() == 0);
  CHECK_FALSE(rig.sniff([](const CanFrame& f) { return f.id == 0x000 && f.data[1] == 0x11; }, 200ms));
}

namespace {
int set_txqueuelen(const std::string& interface, int frames) {
  ifreq request{};
  std::snprintf(request.ifr_name, sizeof request.ifr_name, "%s", interface.c_str());
  request.ifr_qlen = frames;
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  const int result = fd < 0 ? -1 : ::ioctl(fd, SIOCSIFTXQLEN, &request);
  if (fd >= 0) ::close(fd);
  return result;
}
}  // namespace

TEST_CASE(
    "can: diagnostics over rtnetlink: vcan0's txqueuelen as set and no CAN state or counters (vcan has "
    "none)") {
  rispa::kernel_checks::require_can();
  const std::string interface = rispa::kernel_checks::can_interface();
  linux_backend::LinuxCanMonitor monitor(interface);
  const int original = monitor.read().txqueuelen;
  REQUIRE(original >= 0);
  for (const int frames : {3, 1, 64}) {
    REQUIRE(set_txqueuelen(interface, frames) == 0);
    const CanBusDiagnostics d = monitor.read();
    CHECK(d.txqueuelen == frames);
    CHECK(d.state == CanBusState::unknown);  // vcan is no CAN controller: no IFLA_INFO_DATA state
    CHECK_FALSE(d.counters_known);
  }
  // ENOBUFS needs a queue that fills: vcan delivers each frame within the send call and never stops its
  // queue, so even with txqueuelen 1 a burst of sends all succeed and the driver counts no drop.
  REQUIRE(set_txqueuelen(interface, 1) == 0);
  const std::array<can_filter, vn::kReceiveFilterCount> filters = vn::receive_filters(kNode);
  linux_backend::LinuxCanSocket socket(interface, filters, vn::kErrorMask);
  vn::ValveNode valves(Rig::config(), socket);
  const std::array<double, 5> setpoints{10.0, 20.0, 30.0, 40.0, 50.0};
  int missed = 0;
  for (int i = 0; i < 500; ++i) {
    if (valves.write_setpoints(setpoints, now() + i * kPeriod) != WriteStatus::ok) ++missed;
  }
  CHECK(missed == 0);
  CHECK(valves.tx_enobufs() == 0);
  REQUIRE(set_txqueuelen(interface, original) == 0);
  std::printf("vcan0: txqueuelen %d restored; 1000 frames sent with txqueuelen 1, ENOBUFS %llu\n", original,
              static_cast<unsigned long long>(valves.tx_enobufs()));
}

// Plays the CAN valve node (drivers/README.md, "Valves") on a SocketCAN interface, for the kernel
// tests: a separate process, so the driver under test talks to a peer through the kernel's CAN
// stack exactly as it talks to the real node. Deliberately written against raw SocketCAN with its
// own frame coding, not the project's protocol.hpp, so that a coding error in the driver cannot
// cancel out against the same error here.
//
// Behaviour, as the real node:
//   - at start-up a boot-up message (0x700+N, [0x00]), then pre-operational;
//   - heartbeat every 100 ms with its NMT state; NMT start / stop / pre-operational / reset;
//   - in operational: RPDO1/RPDO2 set-points (uint16 LE, 0..65535 <-> 0..100 kPa) become its
//     outputs, answered at once by TPDO1/TPDO2 with the measured pressure (= the output here);
//     no RPDO for 100 ms vents the outputs.
// Test-harness commands on id 0x7F0 (outside the driver's receive filter), data[0]:
//   'Q' go quiet (send nothing), 'R' resume, 'E' send EMCY with code data[1..2] (LE) and error
//   register data[3], 'F' send TPDO1 with the words in data[1..6] (channels 1-3, LE; channel 4 = 0),
//   'O' send traffic the driver must not see (node N+1's boot-up heartbeat, EMCY and TPDO1, id 0x123,
//   and our TPDO1 id as an extended frame and as a remote request), 'X' exit.
// Every event is printed on stderr prefixed "peer:".
//   valve_node_peer <interface> [node id, default 0x10]
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace {

constexpr double kFullScaleKpa = 100.0;
constexpr auto kHeartbeatPeriod = std::chrono::milliseconds(100);
constexpr auto kRpdoTimeout = std::chrono::milliseconds(100);
constexpr canid_t kHarnessId = 0x7F0;

constexpr std::uint8_t kBootUp = 0x00;
constexpr std::uint8_t kStopped = 0x04;
constexpr std::uint8_t kOperational = 0x05;
constexpr std::uint8_t kPreOperational = 0x7F;

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

using Clock = std::chrono::steady_clock;

std::uint16_t to_raw(double kpa) {
  const double scaled = std::round(kpa / kFullScaleKpa * 65535.0);
  return static_cast<std::uint16_t>(scaled < 0.0 ? 0.0 : scaled > 65535.0 ? 65535.0 : scaled);
}
double to_kpa(std::uint8_t low, std::uint8_t high) {
  return static_cast<double>(static_cast<unsigned>(low) | (static_cast<unsigned>(high) << 8U)) *
         kFullScaleKpa / 65535.0;
}

class Peer {
 public:
  Peer(int fd, std::uint8_t node_id) : fd_(fd), node_id_(node_id) {}

  void boot() {
    state_ = kPreOperational;
    outputs_kpa_.fill(0.0);
    send_byte(0x700U + node_id_, kBootUp);
    std::fprintf(stderr, "peer: node 0x%02x booted, pre-operational\n", node_id_);
    last_heartbeat_ = Clock::now();
  }

  void handle(const can_frame& f) {
    if ((f.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) != 0) return;
    const canid_t id = f.can_id & CAN_SFF_MASK;
    if (id == kHarnessId && f.len >= 1) return harness(f);
    if (quiet_) return;
    if (id == 0x000 && f.len == 2 && (f.data[1] == node_id_ || f.data[1] == 0)) return nmt(f.data[0]);
    if ((id == 0x200U + node_id_ || id == 0x300U + node_id_) && state_ == kOperational) {
      if (f.len != 8) {
        std::fprintf(stderr, "peer: RPDO 0x%03x of length %u ignored\n", id, f.len);
        return;
      }
      const std::size_t first = id == 0x200U + node_id_ ? 0 : 4;
      for (std::size_t i = 0; i < 4; ++i) outputs_kpa_[first + i] = to_kpa(f.data[2 * i], f.data[2 * i + 1]);
      last_rpdo_ = Clock::now();
      vented_ = false;
      send_tpdo(first == 0 ? 0 : 1);
    }
  }

  void tick() {
    const auto now = Clock::now();
    if (quiet_) return;
    if (now - last_heartbeat_ >= kHeartbeatPeriod) {
      send_byte(0x700U + node_id_, state_);
      last_heartbeat_ = now;
    }
    if (state_ == kOperational && !vented_ && now - last_rpdo_ > kRpdoTimeout) vent("no RPDO for 100 ms");
  }

 private:
  void nmt(std::uint8_t command) {
    switch (command) {
      case 0x01:
        state_ = kOperational;
        last_rpdo_ = Clock::now();
        vented_ = true;  // nothing commanded yet
        std::fprintf(stderr, "peer: NMT start, operational\n");
        break;
      case 0x02:
        state_ = kStopped;
        vent("NMT stop");
        break;
      case 0x80:
        state_ = kPreOperational;
        vent("NMT enter pre-operational");
        break;
      case 0x81:
      case 0x82:
        std::fprintf(stderr, "peer: NMT reset\n");
        boot();
        break;
      default:
        std::fprintf(stderr, "peer: unknown NMT command 0x%02x\n", command);
    }
  }

  void vent(const char* why) {
    outputs_kpa_.fill(0.0);
    vented_ = true;
    std::fprintf(stderr, "peer: vented (%s)\n", why);
    if (state_ == kOperational) {
      send_tpdo(0);
      send_tpdo(1);
    }
  }

  void harness(const can_frame& f) {
    switch (f.data[0]) {
      case 'Q':
        quiet_ = true;
        std::fprintf(stderr, "peer: quiet\n");
        break;
      case 'R':
        quiet_ = false;
        last_heartbeat_ = Clock::now() - kHeartbeatPeriod;  // beat at once
        std::fprintf(stderr, "peer: resumed\n");
        break;
      case 'E': {
        can_frame emcy{};
        emcy.can_id = 0x080U + node_id_;
        emcy.len = 8;
        emcy.data[0] = f.data[1];
        emcy.data[1] = f.data[2];
        emcy.data[2] = f.data[3];
        send(emcy);
        std::fprintf(stderr, "peer: EMCY 0x%02x%02x sent\n", f.data[2], f.data[1]);
        break;
      }
      case 'F': {
        can_frame tpdo{};
        tpdo.can_id = 0x180U + node_id_;
        tpdo.len = 8;
        std::memcpy(tpdo.data, f.data + 1, 6);
        send(tpdo);
        std::fprintf(stderr, "peer: TPDO1 with chosen words sent\n");
        break;
      }
      case 'O':
        other_traffic();
        break;
      case 'X':
        g_stop = 1;
        break;
      default:
        std::fprintf(stderr, "peer: unknown harness command 0x%02x\n", f.data[0]);
    }
  }

  // What another node on the same bus sends: none of it may reach the driver of node N.
  void other_traffic() {
    const auto other = static_cast<std::uint8_t>(node_id_ + 1U);
    send_byte(0x700U + other, kBootUp);
    can_frame f{};
    f.can_id = 0x080U + other;
    f.len = 8;
    f.data[0] = 0x10;  // EMCY 0x1000, generic error
    f.data[1] = 0x10;
    f.data[2] = 0x01;
    send(f);
    f = {};
    f.can_id = 0x180U + other;
    f.len = 8;
    std::memset(f.data, 0xFF, 8);  // full scale on every channel
    send(f);
    f = {};
    f.can_id = 0x123;
    f.len = 3;
    send(f);
    f = {};
    f.can_id = (0x180U + node_id_) | CAN_EFF_FLAG;
    f.len = 8;
    send(f);
    f = {};
    f.can_id = (0x180U + node_id_) | CAN_RTR_FLAG;
    send(f);
    std::fprintf(stderr, "peer: node 0x%02x traffic sent\n", other);
  }

  void send_tpdo(std::size_t pdo) {
    can_frame f{};
    f.can_id = (pdo == 0 ? 0x180U : 0x280U) + node_id_;
    f.len = 8;
    for (std::size_t i = 0; i < 4; ++i) {
      const std::uint16_t raw = to_raw(outputs_kpa_[pdo * 4 + i]);
      f.data[2 * i] = static_cast<std::uint8_t>(raw & 0xFFU);
      f.data[2 * i + 1] = static_cast<std::uint8_t>(raw >> 8U);
    }
    send(f);
  }

  void send_byte(canid_t id, std::uint8_t value) {
    can_frame f{};
    f.can_id = id;
    f.len = 1;
    f.data[0] = value;
    send(f);
  }

  void send(const can_frame& f) {
    if (::write(fd_, &f, sizeof f) != static_cast<ssize_t>(sizeof f)) {
      std::fprintf(stderr, "peer: send 0x%03x failed: %s\n", f.can_id, std::strerror(errno));
    }
  }

  int fd_;
  std::uint8_t node_id_;
  std::uint8_t state_ = kBootUp;
  bool quiet_ = false;
  bool vented_ = true;
  std::array<double, 8> outputs_kpa_{};
  Clock::time_point last_heartbeat_{};
  Clock::time_point last_rpdo_{};
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: %s <interface> [node id]\n", argv[0]);
    return 2;
  }
  char* end = nullptr;
  const unsigned long node = argc == 3 ? std::strtoul(argv[2], &end, 0) : 0x10UL;
  if ((argc == 3 && *end != '\0') || node < 1 || node > 126) {
    std::fprintf(stderr, "peer: node id '%s' is not 1..126\n", argv[2]);
    return 2;
  }
  const unsigned index = ::if_nametoindex(argv[1]);
  if (index == 0) {
    std::fprintf(stderr, "peer: CAN interface %s: %s\n", argv[1], std::strerror(errno));
    return 1;
  }
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = static_cast<int>(index);
  if (fd < 0 || ::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) < 0) {
    std::fprintf(stderr, "peer: CAN_RAW socket on %s: %s\n", argv[1], std::strerror(errno));
    return 1;
  }
  // Never outlive the checks that started us (an aborted check must not leave a node beating on the bus).
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);

  Peer peer(fd, static_cast<std::uint8_t>(node));
  peer.boot();
  pollfd pfd{fd, POLLIN, 0};
  while (g_stop == 0) {
    if (::poll(&pfd, 1, 5) > 0 && (pfd.revents & POLLIN) != 0) {
      can_frame f{};
      if (::read(fd, &f, sizeof f) == static_cast<ssize_t>(sizeof f)) peer.handle(f);
    }
    peer.tick();
  }
  std::fprintf(stderr, "peer: exit\n");
  ::close(fd);
  return 0;
}

// The hot-path calls (sensor read, valve poll and write, e-stop poll) and the simulated world's
// advance must not allocate, in normal operation and while recovering from faults. A counting
// global operator new (this executable only) checks it.
#include <catch2/catch.hpp>
#include <cstdlib>
#include <new>

#include "rig.hpp"

namespace {
thread_local bool g_counting = false;
thread_local long g_allocations = 0;
}  // namespace

// Every non-aligned form is replaced, so all of them pair malloc with free (AddressSanitizer checks
// that pairing too); GCC cannot see the pairing through inlining.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
namespace {
void* counted_malloc(std::size_t size) noexcept {
  if (g_counting) ++g_allocations;
  return std::malloc(size == 0 ? 1 : size);
}
}  // namespace

void* operator new(std::size_t size) {
  if (void* p = counted_malloc(size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  if (void* p = counted_malloc(size)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept { return counted_malloc(size); }
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept { return counted_malloc(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

using namespace rispa::drivers;
using namespace rispa::drivers::testing;

namespace {
// Counts the allocations of n periods.
long allocations_in(Rig& rig, int n) {
  g_allocations = 0;
  g_counting = true;
  for (int i = 0; i < n; ++i) {
    for (std::size_t ch = 0; ch < kChannels; ++ch) rig.plant.distance_mm[ch] = 8.0 + 0.01 * (i % 7);
    rig.step();
    (void)rig.lines.poll_estop();
  }
  g_counting = false;
  return g_allocations;
}
}  // namespace

TEST_CASE("the counter sees allocations") {
  g_allocations = 0;
  g_counting = true;
  int* volatile p = new int(3);  // volatile: the compiler may not elide the pair
  g_counting = false;
  delete p;
  CHECK(g_allocations == 1);
}

TEST_CASE("no allocation per period in normal operation") {
  Rig rig;
  rig.sensors.init();
  rig.board.advance_to(rig.now);
  REQUIRE(rig.valves.start(rig.now) == IoStatus::ok);
  rig.setpoints_kpa = {10, 20, 30, 40, 50};
  rig.steps(10);
  CHECK(allocations_in(rig, 100) == 0);
}

TEST_CASE("no allocation per period while faults come and go") {
  Rig rig;
  rig.sensors.init();
  rig.board.advance_to(rig.now);
  REQUIRE(rig.valves.start(rig.now) == IoStatus::ok);
  rig.steps(10);
  sim::SensorFaults gone;
  gone.disconnected = true;
  rig.board.sensor(1).set_faults(gone);
  rig.board.i2c("/dev/i2c-1").set_nack_rate(0.05, 7);
  rig.board.can().set_bus_off(true);
  rig.board.node().raise_emcy(0x8130, 0x11);
  CHECK(allocations_in(rig, 20) == 0);
  rig.board.sensor(1).set_faults({});  // re-initialised inside read()
  rig.board.can().set_bus_off(false);
  rig.board.can().inject_enobufs(3);
  rig.board.node().reset();
  rig.board.estop().drive(true);
  CHECK(allocations_in(rig, 30) == 0);
}

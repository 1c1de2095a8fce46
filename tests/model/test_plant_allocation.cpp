// The plant's real-time calls allocate nothing. Two independent checks:
//  - Eigen's own: this target defines EIGEN_RUNTIME_NO_MALLOC for the plant's sources too, so any Eigen
//    heap allocation inside them asserts while allocation is disallowed;
//  - a malloc counter: this executable interposes malloc and friends (forwarding to glibc's __libc_*),
//    which sees every heap allocation, Eigen's, the standard library's and operator new's.

#include <catch2/catch.hpp>
#include <cstddef>
#include <cstdlib>
#include <vector>

#include "../support/skip.hpp"
#include "rispa/model/simulated_plant.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define RISPA_COUNT_MALLOC 0
#else
#define RISPA_COUNT_MALLOC 1
#endif

#if RISPA_COUNT_MALLOC
namespace {
std::size_t g_allocations = 0;
}

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);

void* malloc(std::size_t size) {
  ++g_allocations;
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  ++g_allocations;
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, std::size_t size) {
  ++g_allocations;
  return __libc_realloc(pointer, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  ++g_allocations;
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  ++g_allocations;
  *out = __libc_memalign(alignment, size);
  return *out != nullptr ? 0 : 12;  // ENOMEM
}
}
#endif

using namespace rispa::model;

TEST_CASE("advance(), set-points and sensor reads do not allocate") {
#if !RISPA_COUNT_MALLOC
  rispa::testing::skip_test("malloc interposition is not possible under AddressSanitizer");
#else
  SimulatedPlant plant(RingParameters::defaults(2), PlantRealism{});
  std::vector<double> setpoints(plant.hcs_count(), 0.0);
  const std::size_t before_check = g_allocations;
  void* probe = std::malloc(16);  // the counter sees allocations
  std::free(probe);
  REQUIRE(g_allocations == before_check + 1);

  double counts_sum = 0.0;
  const std::size_t before = g_allocations;
  Eigen::internal::set_is_malloc_allowed(false);
  for (int tick = 0; tick < 1000; ++tick) {
    for (std::size_t i = 0; i < setpoints.size(); ++i)
      setpoints[i] = 20e3 + 10.0 * tick + 100.0 * static_cast<double>(i);
    plant.set_pressure_setpoints_pa(setpoints);
    plant.advance(0.02);
    for (std::size_t i = 0; i < plant.hcs_count(); ++i) counts_sum += plant.sensor_counts(i);
    counts_sum += plant.energy_j();
  }
  plant.advance(0.013);  // a new substep: the exponentials are recomputed, still without allocation
  plant.reset();
  Eigen::internal::set_is_malloc_allowed(true);
  const std::size_t allocations = g_allocations - before;
  CHECK(allocations == 0);
  CHECK(counts_sum > 0.0);
#endif
}

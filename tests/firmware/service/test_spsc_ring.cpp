#include <catch2/catch.hpp>
#include <cstdint>
#include <memory>
#include <thread>

#include "alloc_counter.hpp"
#include "rispa/service/spsc_ring.hpp"

using rispa::service::SpscRing;

TEST_CASE("spsc ring is FIFO, bounded and reports full and empty") {
  SpscRing<int, 8> ring;
  CHECK(ring.empty());
  CHECK_FALSE(ring.try_pop().has_value());
  for (int i = 0; i < 8; ++i) REQUIRE(ring.try_push(i));
  CHECK(ring.size() == 8);
  CHECK_FALSE(ring.try_push(99));  // full: refused, not overwritten
  for (int i = 0; i < 8; ++i) CHECK(ring.try_pop().value() == i);
  CHECK(ring.empty());
  // Many wrap-arounds of the index mask.
  for (int i = 0; i < 1000; ++i) {
    REQUIRE(ring.try_push(i));
    REQUIRE(ring.try_push(-i));
    CHECK(ring.try_pop().value() == i);
    CHECK(ring.try_pop().value() == -i);
  }
}

TEST_CASE("spsc ring push and pop do not allocate") {
  auto ring = std::make_unique<SpscRing<std::array<double, 16>, 64>>();
  rispa::testing::AllocationCounter counter;
  std::array<double, 16> record{};
  for (int i = 0; i < 10'000; ++i) {
    record[0] = i;
    ring->try_push(record);
    if ((i & 1) == 0) CHECK(ring->try_pop().has_value());
  }
  CHECK(counter.allocations() == 0);
}

TEST_CASE("spsc ring hands every value across threads in order") {
  constexpr uint64_t kCount = 200'000;
  auto ring = std::make_unique<SpscRing<uint64_t, 256>>();
  uint64_t out_of_order = 0;
  uint64_t received = 0;
  std::thread consumer([&] {
    uint64_t expected = 0;
    while (expected < kCount) {
      if (const auto value = ring->try_pop()) {
        if (*value != expected) ++out_of_order;
        expected = *value + 1;
        ++received;
      } else {
        std::this_thread::yield();  // the build machine has two cores shared with other jobs
      }
    }
  });
  for (uint64_t i = 0; i < kCount;) {
    if (ring->try_push(i)) {
      ++i;
    } else {
      std::this_thread::yield();
    }
  }
  consumer.join();
  CHECK(out_of_order == 0);
  CHECK(received == kCount);
}

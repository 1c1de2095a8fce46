#include <catch2/catch.hpp>
#include <cstdint>
#include <memory>
#include <new>
#include <string>
#include <thread>
#include <vector>

#include "alloc_counter.hpp"

using rispa::testing::AllocationCounter;

namespace {
// Storing through a volatile pointer keeps the compiler from eliding the new/delete pairs
// (allowed since C++14), which would make the counts meaningless.
void* volatile escaped = nullptr;
}  // namespace

TEST_CASE("alloc counter counts every operator new on this thread") {
  AllocationCounter counter;
  auto* one = new int(7);
  escaped = one;
  delete one;
  // Read before CHECK: Catch's own bookkeeping allocates on this thread too.
  const uint64_t single_new = counter.allocations();
  const uint64_t single_delete = counter.deallocations();

  auto* array = new int[16];
  escaped = array;
  delete[] array;
  auto* nothrow = new (std::nothrow) double(1.0);
  escaped = nothrow;
  delete nothrow;
  struct alignas(64) Line {
    char bytes[64];
  };
  auto* aligned = new Line{};
  escaped = aligned;
  const bool is_aligned = reinterpret_cast<std::uintptr_t>(aligned) % 64 == 0;
  delete aligned;
  const uint64_t all_new = counter.allocations();
  const uint64_t all_delete = counter.deallocations();
  CHECK(single_new == 1);
  CHECK(single_delete == 1);
  CHECK(is_aligned);
  CHECK(all_new == 4);
  CHECK(all_delete == 4);

  std::vector<int> grows;
  const uint64_t before_growth = counter.allocations();
  for (int i = 0; i < 100; ++i) grows.push_back(i);
  CHECK(counter.allocations() > before_growth);
}

TEST_CASE("alloc counter sees zero for code that does not allocate") {
  std::vector<int> reserved;
  reserved.reserve(100);
  AllocationCounter counter;
  int sum = 0;
  for (int i = 0; i < 100; ++i) {
    reserved.push_back(i);
    sum += reserved.back();
  }
  const std::string short_text = "sso";  // fits the small-string buffer
  const uint64_t allocations = counter.allocations();
  CHECK(sum == 4950);
  CHECK(short_text.size() == 3);
  CHECK(allocations == 0);
}

TEST_CASE("alloc counter does not count other threads") {
  AllocationCounter counter;
  std::thread worker([] {
    AllocationCounter mine;
    auto data = std::make_unique<std::vector<int>>(1000);
    escaped = data.get();
    const uint64_t allocations = mine.allocations();
    CHECK(allocations == 2);
  });
  const uint64_t after_spawn = counter.allocations();  // std::thread allocates its state here
  worker.join();
  const uint64_t after_join = counter.allocations();
  CHECK(after_join == after_spawn);
}

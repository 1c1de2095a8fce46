#pragma once
// Counts heap allocations made through operator new (every variant, replaced globally by
// alloc_counter.cpp) on the calling thread, so a test can assert that the control loop allocates
// nothing: link the OBJECT library rispa_alloc_counter into the test executable.
//
//   rispa::testing::AllocationCounter counter;   // counts on this thread from here
//   run_10000_periods();
//   REQUIRE(counter.allocations() == 0);
//
// Only operator new is seen: malloc called directly (C libraries) is not counted.

#include <cstdint>

namespace rispa::testing {

// Allocations (operator new calls) made by the calling thread since it started.
uint64_t thread_allocations() noexcept;
// Deallocations (operator delete calls of non-null pointers) by the calling thread.
uint64_t thread_deallocations() noexcept;

// Counts the calling thread's allocations between construction and allocations().
class AllocationCounter {
 public:
  AllocationCounter() noexcept
      : start_allocations_(thread_allocations()), start_deallocations_(thread_deallocations()) {}
  [[nodiscard]] uint64_t allocations() const noexcept { return thread_allocations() - start_allocations_; }
  [[nodiscard]] uint64_t deallocations() const noexcept {
    return thread_deallocations() - start_deallocations_;
  }

 private:
  uint64_t start_allocations_;
  uint64_t start_deallocations_;
};

}  // namespace rispa::testing

// The mailbox's retire ring is single-producer single-consumer: the control thread retires, one
// non-RT thread frees. A second consuming thread is refused instead of racing the first (two
// consumers of an SPSC ring double-pop, i.e. double-free a program).

#include <catch2/catch.hpp>
#include <stdexcept>
#include <thread>

#include "rispa/daemon/mailbox.hpp"

TEST_CASE("the retire ring has one consumer: collect_retired from a second thread throws",
          "[daemon][mailbox]") {
  rispa::daemon::Mailbox mailbox;
  mailbox.collect_retired();  // this thread becomes the consumer
  mailbox.collect_retired();  // and stays one
  bool refused = false;
  std::thread other([&] {
    try {
      mailbox.collect_retired();
    } catch (const std::logic_error&) {
      refused = true;
    }
  });
  other.join();
  CHECK(refused);
  CHECK_NOTHROW(mailbox.collect_retired());
}

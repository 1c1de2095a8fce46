#pragma once
// rispa-web's link to rispad: a thread that subscribes on the command socket, fills the History with
// samples and status lines, marks it disconnected the moment the stream ends, and subscribes again
// (every second) until stopped.

#include <atomic>
#include <string>
#include <thread>

#include "history.hpp"

namespace rispa::web {

class Feed {
 public:
  Feed(std::string socket_path, double rate_hz, History& history);
  ~Feed();
  Feed(const Feed&) = delete;
  Feed& operator=(const Feed&) = delete;
  Feed(Feed&&) = delete;
  Feed& operator=(Feed&&) = delete;

 private:
  void run();
  void stream();  // one subscription, until it ends (throws why)

  std::string socket_path_;
  double rate_hz_;
  History& history_;
  std::atomic<bool> stopping_{false};
  std::thread thread_;
};

}  // namespace rispa::web

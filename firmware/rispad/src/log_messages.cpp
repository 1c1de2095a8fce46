#include "rispa/daemon/log_messages.hpp"

#include <array>
#include <cstddef>

namespace rispa::daemon::messages {
namespace {

constexpr std::size_t kStates = 6;
constexpr auto kFaults = static_cast<std::size_t>(kFaultCount);

// Texts with static storage duration, one per fault: "fault <name>: safe state, all channels vented".
struct FaultTexts {
  std::array<std::array<char, 96>, kFaults> text{};
  std::array<service::LogMessage, kFaults> message{};
  FaultTexts() noexcept {
    for (std::size_t i = 0; i < kFaults; ++i) {
      const char* name = fault_name(static_cast<Fault>(FaultMask{1} << i));
      const std::array<const char*, 3> parts = {"fault ", name, ": safe state, all channels vented"};
      std::size_t k = 0;
      for (const char* part : parts) {
        for (const char* c = part; *c != '\0' && k + 1 < text[i].size(); ++c) text[i][k++] = *c;
      }
      text[i][k] = '\0';
      message[i] = service::LogMessage{
          service::Severity::error, text[i].data(), {"hcs", "value", "t_s", nullptr}, false};
    }
  }
};

struct StateTexts {
  std::array<service::LogMessage, kStates> message{};
  StateTexts() noexcept {
    static constexpr std::array<const char*, kStates> kTexts = {
        "state boot", "state self_test: checking devices",       "state idle (vented)", "state running",
        "state hold", "state safe (vented, latched until reset)"};
    for (std::size_t i = 0; i < kStates; ++i) {
      const auto severity = i == kStates - 1 ? service::Severity::error : service::Severity::notice;
      message[i] = service::LogMessage{severity, kTexts[i], {"t_s", nullptr, nullptr, nullptr}, false};
    }
  }
};

const FaultTexts& fault_texts() noexcept {
  static const FaultTexts texts;
  return texts;
}

const StateTexts& state_texts() noexcept {
  static const StateTexts texts;
  return texts;
}

std::size_t bit_index(Fault fault) noexcept {
  const auto mask = static_cast<FaultMask>(fault);
  for (std::size_t i = 0; i < kFaults; ++i) {
    if (((mask >> i) & 1U) != 0) return i;
  }
  return 0;
}

}  // namespace

const service::LogMessage& entered(State state) noexcept {
  return state_texts().message[static_cast<std::size_t>(state)];
}

const service::LogMessage& fault(Fault fault) noexcept { return fault_texts().message[bit_index(fault)]; }

void prepare() noexcept {
  (void)fault_texts();
  (void)state_texts();
}

}  // namespace rispa::daemon::messages

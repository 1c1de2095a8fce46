#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <catch2/catch.hpp>
#include <cstring>
#include <thread>

#include "rispa/service/rt_setup.hpp"

using rispa::service::RtRequest;

// Each case runs its checks on a fresh thread: the test process's main thread keeps its policy.
template <typename F>
void on_thread(F body) {
  std::thread worker(body);
  worker.join();
}

TEST_CASE("SCHED_FIFO set-up is reported as it really is") {
  on_thread([] {
    const auto step = rispa::service::set_fifo_priority(10);
    int policy = 0;
    sched_param param{};
    REQUIRE(::pthread_getschedparam(::pthread_self(), &policy, &param) == 0);
    INFO(step.detail);
    CHECK(step.name == "sched_fifo");
    // ok exactly when the thread now runs SCHED_FIFO at 10 (root or LimitRTPRIO); otherwise errno.
    CHECK(step.ok == (policy == SCHED_FIFO && param.sched_priority == 10));
    if (!step.ok) CHECK(step.detail.find(std::strerror(step.error_number)) != std::string::npos);

    const auto invalid = rispa::service::set_fifo_priority(100);
    CHECK_FALSE(invalid.ok);
    CHECK(invalid.error_number == EINVAL);
    CHECK(invalid.detail == std::string("priority 100: ") + std::strerror(EINVAL));
  });
}

TEST_CASE("CPU affinity and thread name are applied and checked") {
  on_thread([] {
    const auto pinned = rispa::service::set_cpu_affinity({0});
    CHECK(pinned.ok);
    CHECK(pinned.detail == "cpus 0");
    cpu_set_t set;
    REQUIRE(::pthread_getaffinity_np(::pthread_self(), sizeof(set), &set) == 0);
    CHECK(CPU_COUNT(&set) == 1);
    CHECK(CPU_ISSET(0, &set));

    const auto bad_cpu = rispa::service::set_cpu_affinity({-1});
    CHECK_FALSE(bad_cpu.ok);
    CHECK(bad_cpu.error_number == EINVAL);

    CHECK(rispa::service::set_thread_name("rispa-control").ok);
    char name[16] = {};
    REQUIRE(::pthread_getname_np(::pthread_self(), name, sizeof(name)) == 0);
    CHECK(std::string(name) == "rispa-control");
    const auto too_long = rispa::service::set_thread_name("a-name-longer-than-15");
    CHECK_FALSE(too_long.ok);
    CHECK(too_long.error_number == ERANGE);
  });
}

TEST_CASE("full real-time set-up reports every step in order") {
  on_thread([] {
    RtRequest request;
    request.fifo_priority = 5;
    request.cpus = {0};
    request.thread_name = "rispa-test";
    request.prefault_stack_bytes = 256 * 1024;
    // ASan and TSan reserve terabytes of shadow memory: mlockall there fails or takes very long.
    request.lock_memory = !RISPA_SANITIZED;
    const auto report = rispa::service::setup_realtime_thread(request);
    std::vector<std::string> names;
    for (const auto& step : report.steps) names.push_back(step.name);
    std::vector<std::string> expected{"thread_name", "cpu_affinity", "sched_fifo"};
    if (request.lock_memory) expected.push_back("mlockall");
    expected.push_back("prefault_stack");
    CHECK(names == expected);
    CHECK(report.steps.back().ok);
    CHECK(report.steps.back().detail == "256 KiB");
    const auto report_json = report.to_json();
    CHECK(report_json["ok"].get<bool>() == report.all_ok());
    CHECK(report_json["steps"].size() == expected.size());
    CHECK(report.failures().empty() == report.all_ok());
    CHECK(report.summary().find(report.all_ok() ? "ok" : "DEGRADED") != std::string::npos);
    if (request.lock_memory) ::munlockall();
  });

  rispa::service::RtReport failing;
  failing.steps.push_back(rispa::service::set_fifo_priority(0));  // invalid for SCHED_FIFO
  CHECK_FALSE(failing.all_ok());
  REQUIRE(failing.failures().size() == 1);
  CHECK(failing.failures()[0].rfind("sched_fifo: priority 0: ", 0) == 0);
  CHECK(failing.summary().find("DEGRADED") != std::string::npos);
}

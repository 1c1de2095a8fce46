// The real-time readiness checks against fake /proc and /sys trees: each check's pass, warn and fail, and the
// latency verdict and cyclictest parsing of rispad --check-rt.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>

#include "rispa/service/latency_probe.hpp"
#include "rispa/service/rt_readiness.hpp"

namespace fs = std::filesystem;
using rispa::service::ReadinessLine;
using rispa::service::SystemView;
using rispa::service::Verdict;

namespace {

// A fake machine: proc/ and sys/ under a scratch directory, a non-RT kernel with nothing set up.
struct FakeMachine {
  fs::path root = fs::temp_directory_path() / ("rispa-rt-" + std::to_string(::getpid()) + "-" +
                                               std::to_string(reinterpret_cast<std::uintptr_t>(this)));
  SystemView view;

  FakeMachine() {
    fs::create_directories(root);
    view.proc_root = root / "proc";
    view.sys_root = root / "sys";
    view.kernel_version = "#1 SMP PREEMPT_DYNAMIC Debian 6.1.123-1";
    view.rtprio_limit = 0;
    view.memlock_limit_bytes = 8 << 20;
    write("proc/self/status", "Name:\trispad\nCapEff:\t0000000000000000\nCpus_allowed_list:\t0-3\n");
    write("proc/self/cgroup", "0::/user.slice\n");
    write("proc/sys/kernel/sched_rt_runtime_us", "950000\n");
    write("proc/sys/kernel/sched_rt_period_us", "1000000\n");
    write("proc/cmdline", "console=ttyS0 root=/dev/mmcblk0p2\n");
  }
  ~FakeMachine() { fs::remove_all(root); }
  FakeMachine(const FakeMachine&) = delete;
  FakeMachine& operator=(const FakeMachine&) = delete;

  void write(const std::string& relative, const std::string& text) const {
    fs::create_directories((root / relative).parent_path());
    std::ofstream(root / relative) << text;
  }
  [[nodiscard]] ReadinessLine line(const std::string& check, int cpu = 3, int priority = 80) const {
    for (auto& line : rispa::service::check_rt_readiness(view, {priority, cpu})) {
      if (line.check == check) return line;
    }
    FAIL("no line " << check);
    return {};
  }
};

void require(const ReadinessLine& line, Verdict verdict, const std::string& finding_part = "") {
  INFO(rispa::service::format_line(line));
  CHECK(line.verdict == verdict);
  CHECK(line.finding.find(finding_part) != std::string::npos);
  CHECK(line.fix.empty() == (verdict == Verdict::pass));  // every warn and fail says what to do
}

}  // namespace

TEST_CASE("rt readiness: preemption model from /sys/kernel/realtime and uname -v", "[rt_readiness]") {
  FakeMachine machine;
  const auto non_rt = machine.line("preemption");
  require(non_rt, Verdict::warn, "not a PREEMPT_RT kernel");
  CHECK(non_rt.fix.find("linux-image-rt-arm64") != std::string::npos);
  machine.view.kernel_version = "#1 SMP PREEMPT_RT Debian 6.1.123-1";
  require(machine.line("preemption"), Verdict::pass, "uname -v");
  machine.view.kernel_version = "#1 SMP PREEMPT_DYNAMIC";
  machine.write("sys/kernel/realtime", "1\n");
  require(machine.line("preemption"), Verdict::pass, "/sys/kernel/realtime = 1");
}

TEST_CASE("rt readiness: RT throttling", "[rt_readiness]") {
  FakeMachine machine;
  require(machine.line("rt_throttling"), Verdict::pass, "950000 of 1000000");
  machine.write("proc/sys/kernel/sched_rt_runtime_us", "-1\n");
  require(machine.line("rt_throttling"), Verdict::pass, "off");
  machine.write("proc/sys/kernel/sched_rt_runtime_us", "200000\n");
  require(machine.line("rt_throttling"), Verdict::warn, "200000 of 1000000");
  machine.write("proc/sys/kernel/sched_rt_runtime_us", "0\n");
  require(machine.line("rt_throttling"), Verdict::fail, "no CPU time");
  fs::remove(machine.root / "proc/sys/kernel/sched_rt_runtime_us");
  require(machine.line("rt_throttling"), Verdict::warn, "cannot read");
}

TEST_CASE("rt readiness: the configured CPU's isolation and cpuset", "[rt_readiness]") {
  FakeMachine machine;
  require(machine.line("cpu_isolation", -1), Verdict::warn, "no CPU configured");
  const auto not_isolated = machine.line("cpu_isolation", 3);
  require(not_isolated, Verdict::warn, "cpu 3 is not isolated");
  CHECK(not_isolated.fix.find("isolcpus=3 nohz_full=3") != std::string::npos);
  machine.write("sys/devices/system/cpu/isolated", "2-3\n");
  require(machine.line("cpu_isolation", 3), Verdict::pass, "not nohz_full");
  machine.write("sys/devices/system/cpu/isolated", "\n");
  machine.write("proc/cmdline", "quiet isolcpus=domain,managed_irq,3 nohz_full=3\n");
  require(machine.line("cpu_isolation", 3), Verdict::pass, "isolated (isolcpus, nohz_full)");
  machine.write("proc/self/status", "CapEff:\t0\nCpus_allowed_list:\t0-1\n");
  require(machine.line("cpu_isolation", 3), Verdict::fail, "outside this process's cpuset (allowed: 0-1)");
}

TEST_CASE("rt readiness: CPU frequency governor", "[rt_readiness]") {
  FakeMachine machine;
  require(machine.line("cpu_governor", 2), Verdict::pass, "no cpufreq on cpu 2");
  machine.write("sys/devices/system/cpu/cpu2/cpufreq/scaling_governor", "ondemand\n");
  require(machine.line("cpu_governor", 2), Verdict::warn, "'ondemand' on cpu 2");
  machine.write("sys/devices/system/cpu/cpu2/cpufreq/scaling_governor", "performance\n");
  require(machine.line("cpu_governor", 2), Verdict::pass, "performance");
  // No configured CPU: cpu0's governor.
  machine.write("sys/devices/system/cpu/cpu0/cpufreq/scaling_governor", "schedutil\n");
  require(machine.line("cpu_governor", -1), Verdict::warn, "on cpu 0");
}

TEST_CASE("rt readiness: RLIMIT_RTPRIO and RLIMIT_MEMLOCK, or the capabilities that override them",
          "[rt_readiness]") {
  FakeMachine machine;
  require(machine.line("rlimit_rtprio", 3, 80), Verdict::fail, "RLIMIT_RTPRIO 0 < [rt] priority 80");
  machine.view.rtprio_limit = 90;
  require(machine.line("rlimit_rtprio", 3, 80), Verdict::pass, "90 >= [rt] priority 80");
  require(machine.line("rlimit_rtprio", 3, 95), Verdict::fail, "90 < [rt] priority 95");

  require(machine.line("rlimit_memlock"), Verdict::fail, "8192 KiB < 64 MiB");
  machine.view.memlock_limit_bytes = std::uint64_t{128} << 20;
  require(machine.line("rlimit_memlock"), Verdict::warn, "131072 KiB");
  machine.view.memlock_limit_bytes = SystemView::kUnlimited;
  require(machine.line("rlimit_memlock"), Verdict::pass, "unlimited");

  machine.view.rtprio_limit = 0;
  machine.view.memlock_limit_bytes = 0;
  machine.write("proc/self/status", "CapEff:\t0000000000804000\nCpus_allowed_list:\t0-3\n");  // bits 14, 23
  require(machine.line("rlimit_rtprio"), Verdict::pass, "CAP_SYS_NICE");
  require(machine.line("rlimit_memlock"), Verdict::pass, "CAP_IPC_LOCK");
}

TEST_CASE("rt readiness: the cgroup real-time budget trap (RT_GROUP_SCHED)", "[rt_readiness]") {
  FakeMachine machine;
  require(machine.line("rt_group_budget"), Verdict::pass, "RT_GROUP_SCHED off");
  // cgroup v1 with RT group scheduling: systemd's service cgroup gets no budget.
  machine.write("proc/self/cgroup",
                "5:memory:/system.slice/rispad.service\n4:cpu,cpuacct:/system.slice/rispad.service\n");
  machine.write("sys/fs/cgroup/cpu,cpuacct/system.slice/rispad.service/cpu.rt_runtime_us", "0\n");
  const auto trapped = machine.line("rt_group_budget");
  require(trapped, Verdict::fail, "cgroup /system.slice/rispad.service has cpu.rt_runtime_us = 0");
  CHECK(trapped.fix.find("parents first") != std::string::npos);
  machine.write("sys/fs/cgroup/cpu,cpuacct/system.slice/rispad.service/cpu.rt_runtime_us", "950000\n");
  require(machine.line("rt_group_budget"), Verdict::pass, "cpu.rt_runtime_us = 950000");
}

TEST_CASE("rt readiness: the worst line decides, as JSON for status", "[rt_readiness]") {
  FakeMachine machine;
  machine.view.rtprio_limit = 99;
  machine.view.memlock_limit_bytes = SystemView::kUnlimited;
  const auto lines = rispa::service::check_rt_readiness(machine.view, {80, -1});
  CHECK(rispa::service::worst(lines) == Verdict::warn);  // the non-RT kernel, no isolated CPU
  const auto report_json = rispa::service::to_json(lines);
  CHECK(report_json["verdict"] == "warn");
  REQUIRE(report_json["checks"].size() == 7);
  CHECK(report_json["checks"][0]["check"] == "preemption");
  CHECK(report_json["checks"][0]["verdict"] == "warn");
}

TEST_CASE("rt readiness: the latency verdict by the 50 Hz thresholds", "[rt_readiness]") {
  rispa::service::OwnLatency own;
  own.snapshot.period_ns = 20'000'000;
  own.rt_setup.steps.push_back({"sched_fifo", true, 0, "priority 80"});
  auto judged = [&](double p99_us, double max_us) {
    own.figures = {1500, 5.0, 20.0, p99_us, max_us};
    return rispa::service::judge_latency(own, 30.0);
  };
  require(judged(60, 400), Verdict::pass, "p99 60 / max 400 us");
  require(judged(150, 400), Verdict::warn, "within 5 ms");
  require(judged(60, 4000), Verdict::warn, "within 5 ms");
  require(judged(60, 11000), Verdict::fail, "max above 5 ms");
  own.rt_setup.steps[0].ok = false;
  require(judged(60, 400), Verdict::warn, "SCHED_FIFO refused");
  own.figures = {};
  CHECK(rispa::service::judge_latency(own, 30.0).verdict == Verdict::fail);
}

TEST_CASE("rt readiness: cyclictest's histogram output", "[rt_readiness]") {
  const std::string text =
      "# /dev/cpu_dma_latency set to 0us\n000000 000000\n000010 000090\n000011 000009\n000250 000001\n"
      "# Total: 000000100\n# Min Latencies: 00010\n# Avg Latencies: 00012\n# Max Latencies: 00250\n"
      "# Histogram Overflows: 00000\n";
  const auto figures = rispa::service::parse_cyclictest_histogram(text);
  REQUIRE(figures);
  CHECK(figures->samples == 100);
  CHECK(figures->min_us == 10);
  CHECK(figures->p50_us == 10);
  CHECK(figures->p99_us == 11);
  CHECK(figures->max_us == 250);
  CHECK_FALSE(rispa::service::parse_cyclictest_histogram("cyclictest: Operation not permitted\n"));
}

TEST_CASE("rt readiness: the daemon's own clock measures wake-ups", "[rt_readiness]") {
  rispa::service::RtRequest request;
  request.lock_memory = false;
  request.prefault_stack_bytes = 0;
  const auto own = rispa::service::measure_own_latency(0.2, 20'000'000, request);
  CHECK(own.figures.samples == 10);
  CHECK(own.figures.max_us >= own.figures.min_us);
  CHECK(rispa::service::histogram_text(own.snapshot.latency).find("< 10 us") != std::string::npos);
}

#include "rispa/service/latency_probe.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <thread>
#include <vector>

#include "rispa/service/periodic_clock.hpp"

namespace rispa::service {
namespace {

constexpr double kNsPerUs = 1000.0;
constexpr int kCyclictestHistogramUs = 20000;  // one 50 Hz period; longer wake-ups count as overflows

double us(std::int64_t ns) { return static_cast<double>(ns) / kNsPerUs; }

std::string number(double value) {
  std::array<char, 32> text{};
  std::snprintf(text.data(), text.size(), "%.0f", value);
  return text.data();
}

}  // namespace

OwnLatency measure_own_latency(double seconds, std::int64_t period_ns, const RtRequest& request) {
  OwnLatency result;
  TimingStats stats(period_ns);
  const auto ticks = static_cast<std::uint64_t>(std::ceil(seconds * 1e9 / static_cast<double>(period_ns)));
  std::thread thread([&] {
    result.rt_setup = setup_realtime_thread(request);
    RealClock clock(period_ns);
    clock.restart();
    for (std::uint64_t i = 0; i < ticks; ++i) stats.record(clock.wait_next(), 0);
  });
  thread.join();
  result.snapshot = stats.snapshot();
  result.figures = figures_of(result.snapshot.latency);
  return result;
}

LatencyFigures figures_of(const HistogramSnapshot<kLatencyBins>& latency) {
  return {latency.count, us(latency.min_ns), us(latency.percentile_ns(0.5)), us(latency.percentile_ns(0.99)),
          us(latency.max_ns)};
}

std::optional<LatencyFigures> parse_cyclictest_histogram(const std::string& text) {
  std::istringstream lines(text);
  std::string line;
  std::vector<std::uint64_t> bins;
  std::optional<double> min_us, max_us;
  while (std::getline(lines, line)) {
    unsigned long bin = 0;
    unsigned long long count = 0;
    double value = 0;
    if (std::sscanf(line.c_str(), "# Min Latencies: %lf", &value) == 1)
      min_us = value;
    else if (std::sscanf(line.c_str(), "# Max Latencies: %lf", &value) == 1)
      max_us = value;
    else if (line[0] != '#' && std::sscanf(line.c_str(), "%lu %llu", &bin, &count) == 2 && bin < 1'000'000) {
      if (bins.size() <= bin) bins.resize(bin + 1, 0);
      bins[bin] += count;
    }
  }
  std::uint64_t total = 0;
  for (const auto count : bins) total += count;
  if (!min_us || !max_us || total == 0) return std::nullopt;
  auto quantile = [&](double q) {
    const auto rank =
        std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(total))));
    std::uint64_t cumulative = 0;
    for (std::size_t i = 0; i < bins.size(); ++i) {
      cumulative += bins[i];
      if (cumulative >= rank) return static_cast<double>(i);
    }
    return *max_us;
  };
  return LatencyFigures{total, *min_us, quantile(0.5), quantile(0.99), *max_us};
}

std::optional<LatencyFigures> run_cyclictest(double seconds, std::int64_t period_ns, int priority, int cpu,
                                             std::string& why) {
  const auto interval_us = period_ns / 1000;
  const auto loops = static_cast<long long>(std::ceil(seconds * 1e9 / static_cast<double>(period_ns)));
  // Arguments are numbers only: nothing from a file or a client reaches the shell.
  std::string command = "cyclictest -m -q -t 1 -p " + std::to_string(priority) + " -i " +
                        std::to_string(interval_us) + " -l " + std::to_string(loops) + " -h " +
                        std::to_string(kCyclictestHistogramUs);
  if (cpu >= 0) command += " -a " + std::to_string(cpu);
  command += " 2>/dev/null";
  if (std::system("command -v cyclictest >/dev/null 2>&1") != 0) {
    why = "cyclictest not installed (apt install rt-tests)";
    return std::nullopt;
  }
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen(command.c_str(), "r"), ::pclose);
  if (!pipe) {
    why = "cannot start cyclictest";
    return std::nullopt;
  }
  std::string text;
  std::array<char, 4096> buffer{};
  for (std::size_t n = 0; (n = std::fread(buffer.data(), 1, buffer.size(), pipe.get())) > 0;) {
    text.append(buffer.data(), n);
  }
  auto figures = parse_cyclictest_histogram(text);
  if (!figures)
    why = "cyclictest printed no histogram (it needs SCHED_FIFO priority " + std::to_string(priority) + ")";
  return figures;
}

ReadinessLine judge_latency(const OwnLatency& own, double seconds) {
  const auto& f = own.figures;
  const std::string measured = "rispad's clock, " + number(seconds) + " s at " +
                               number(us(own.snapshot.period_ns)) + " us: " + figures_text(f);
  const bool fifo = [&] {
    for (const auto& step : own.rt_setup.steps) {
      if (step.name == "sched_fifo") return step.ok;
    }
    return false;
  }();
  const std::string priority_note = fifo ? "" : " (SCHED_FIFO refused: measured at normal priority)";
  const char* fix =
      "a PREEMPT_RT kernel, an isolated CPU for [rt] cpu, the performance governor (the lines above)";
  if (f.samples == 0) return {"wakeup_latency", Verdict::fail, "no sample measured", fix};
  if (f.max_us > kLatencyWarnMaxUs) {
    return {"wakeup_latency", Verdict::fail, measured + priority_note + ": max above 5 ms, periods run late",
            fix};
  }
  if (f.p99_us > kLatencyPassP99Us || f.max_us > kLatencyPassMaxUs || !fifo) {
    return {"wakeup_latency", Verdict::warn,
            measured + priority_note + ": above p99 100 us / max 500 us, within 5 ms", fix};
  }
  return {"wakeup_latency", Verdict::pass, measured, ""};
}

std::string figures_text(const LatencyFigures& f) {
  return "n " + std::to_string(f.samples) + ": min " + number(f.min_us) + " / p50 " + number(f.p50_us) +
         " / p99 " + number(f.p99_us) + " / max " + number(f.max_us) + " us";
}

std::string histogram_text(const HistogramSnapshot<kLatencyBins>& latency) {
  constexpr std::array<std::size_t, 7> edges_us{10, 20, 50, 100, 200, 500, kLatencyBins};
  std::string text;
  std::size_t bin = 0;
  auto row = [&](const std::string& label, std::uint64_t count) {
    const auto bar = latency.count == 0 ? 0 : static_cast<std::size_t>(40 * count / latency.count);
    std::array<char, 96> line{};
    std::snprintf(line.data(), line.size(), "  %-10s %8llu  ", label.c_str(),
                  static_cast<unsigned long long>(count));
    text += line.data() + std::string(bar, '#') + "\n";
  };
  for (const auto edge : edges_us) {
    std::uint64_t count = 0;
    for (; bin < edge && bin < kLatencyBins; ++bin) count += latency.bins[bin];
    row("< " + std::to_string(edge) + " us", count);
  }
  row(">= 1 ms", latency.overflow);
  return text;
}

}  // namespace rispa::service

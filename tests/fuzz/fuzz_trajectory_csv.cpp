// Fuzzes the trajectory CSV reader (TrajectoryReference::load, from a temporary file as the daemon reads
// it) for one and for five HCS, and samples every accepted trajectory. Contract: a bad file is a
// model::TrajectoryError; an accepted one is sampled inside the stroke with finite rates everywhere
// (reference.hpp: the monotone interpolation never overshoots the samples). Anything else is a finding.

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "rispa/model/reference.hpp"

namespace {

constexpr double kStrokeM = 0.020;  // the model's stroke (hcs_parameters.hpp)
constexpr std::size_t kMaxSampledIntervals = 64;

// One file per process, rewritten for every input and removed at exit.
struct InputFile {
  std::string path = (std::filesystem::temp_directory_path() /
                      ("rispa-fuzz-trajectory-" + std::to_string(::getpid()) + ".csv"))
                         .string();
  ~InputFile() { std::remove(path.c_str()); }
};

const std::string& input_path() {
  static const InputFile file;
  return file.path;
}

void check_sample(const rispa::model::TrajectoryReference& reference, double t_s, std::size_t hcs_count) {
  std::vector<rispa::model::ReferenceSample> out(hcs_count);
  reference.sample(t_s, out);
  for (const auto& sample : out) {
    if (!std::isfinite(sample.z_m) || !std::isfinite(sample.z_dot_m_s) ||
        !std::isfinite(sample.z_ddot_m_s2)) {
      rispa::fuzz::finding("accepted trajectory samples to a non-finite reference");
    }
    if (sample.z_m < -1e-12 || sample.z_m > kStrokeM * (1.0 + 1e-9)) {
      rispa::fuzz::finding("accepted trajectory samples outside the stroke");
    }
  }
}

void check_load(std::size_t hcs_count) {
  try {
    const auto reference =
        rispa::model::TrajectoryReference::load(input_path(), std::vector<double>(hcs_count, kStrokeM));
    const auto times = reference.times_s();
    check_sample(reference, times.front() - 1.0, hcs_count);
    check_sample(reference, times.back() + 1.0, hcs_count);
    const std::size_t intervals = std::min(times.size() - 1, kMaxSampledIntervals);
    for (std::size_t k = 0; k < intervals; ++k) {
      for (const double u : {0.0, 0.25, 0.5, 0.75})
        check_sample(reference, times[k] * (1 - u) + times[k + 1] * u, hcs_count);
    }
  } catch (const rispa::model::TrajectoryError&) {
    // The expected answer to a bad file.
  } catch (const std::exception& error) {
    rispa::fuzz::finding("trajectory error that is not a TrajectoryError", error.what());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  {
    std::ofstream file(input_path(), std::ios::binary | std::ios::trunc);
    file.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    if (!file) rispa::fuzz::finding("cannot write the fuzz input file", input_path());
  }
  check_load(1);
  check_load(5);
  return 0;
}

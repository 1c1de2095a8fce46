#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "../support/temp_file.hpp"
#include "reference_checks.hpp"
#include "rispa/model/reference.hpp"

using namespace rispa::model;
using namespace rispa::testing;

namespace {

// The same stroke for each of `hcs` HCS.
std::vector<double> strokes(std::size_t hcs, double stroke_m = kStrokeM) {
  return std::vector<double>(hcs, stroke_m);
}

// The message of the TrajectoryError that loading `contents` (for 2 HCS) throws.
std::string load_error(const std::string& contents, std::string& path) {
  const TempFile file("bad.csv", contents);
  path = file.path();
  try {
    (void)TrajectoryReference::load(file.path(), strokes(2));
  } catch (const TrajectoryError& error) {
    return error.what();
  }
  FAIL("no TrajectoryError for:\n" << contents);
  return {};
}

void check_rejected(const std::string& contents, int line, const std::string& problem) {
  std::string path;
  const std::string message = load_error(contents, path);
  INFO(message);
  CHECK(message.rfind(path + ":" + std::to_string(line) + ": ", 0) == 0);
  CHECK(message.find(problem) != std::string::npos);
}

}  // namespace

TEST_CASE("Trajectory file: interpolates through the samples and holds outside") {
  const TempFile file("ok.csv",
                      "# a comment\n"
                      "t,z1,z2\n"
                      "\n"
                      "0.0, 0, 5\n"
                      "1.0, 10, 5\n"
                      "2.5, 12, 0\n"
                      "4.0, 3, 20\r\n");
  const TrajectoryReference reference = TrajectoryReference::load(file.path(), strokes(2));
  CHECK(reference.hcs_count() == 2);
  CHECK(reference.duration_s() == 4.0);
  REQUIRE(reference.times_s().size() == 4);
  const double z1[] = {0.0, 0.010, 0.012, 0.003};
  const double z2[] = {0.005, 0.005, 0.0, 0.020};
  for (std::size_t k = 0; k < 4; ++k) {
    const auto at = sample_at(reference, reference.times_s()[k]);
    CHECK(at[0].z_m == Approx(z1[k]).margin(1e-15));
    CHECK(at[1].z_m == Approx(z2[k]).margin(1e-15));
  }
  // Monotone interpolation: never outside the neighbouring samples (hence inside the stroke).
  for (double t = 0.0; t <= 4.0; t += 0.01) {
    const auto at = sample_at(reference, t);
    CHECK(at[0].z_m >= -1e-15);
    CHECK(at[0].z_m <= 0.012 + 1e-15);
    CHECK(at[1].z_m >= -1e-15);
    CHECK(at[1].z_m <= 0.020 + 1e-15);
  }
  // Holds still outside the time range, with zero slope at the ends (ż continuous).
  for (const double t : {-5.0, 0.0, 4.0, 9.0}) {
    for (const auto& s : sample_at(reference, t)) CHECK(s.z_dot_m_s == 0.0);
  }
  CHECK(sample_at(reference, 9.0)[1].z_m == Approx(0.020));
  CHECK(sample_at(reference, 1e-6)[0].z_dot_m_s == Approx(0.0).margin(1e-4));
  // Derivatives inside the intervals (the second derivative jumps at the samples, by design).
  check_derivatives(reference, {0.3, 0.7, 1.4, 2.0, 3.0, 3.7}, 1e-5, 1e-8, 1e-5);
}

TEST_CASE("Trajectory file: one column per HCS for several rings") {
  std::string csv = "t";
  for (int i = 1; i <= 10; ++i) csv += ",z" + std::to_string(i);
  csv += "\n0";
  for (int i = 1; i <= 10; ++i) csv += ",1";
  csv += "\n2";
  for (int i = 1; i <= 10; ++i) csv += "," + std::to_string(i);
  csv += "\n";
  const TempFile file("rings.csv", csv);
  const TrajectoryReference reference = TrajectoryReference::load(file.path(), strokes(10));
  const auto end = sample_at(reference, 2.0);
  REQUIRE(end.size() == 10);
  CHECK(end[9].z_m == Approx(0.010));
}

TEST_CASE("Trajectory file: each problem is named with the file and line") {
  check_rejected("t,z1,z2\n0,1,2\n1,1\n", 3, "missing columns");
  check_rejected("t,z1,z2\n0,1,2\n1,1,2,3\n", 3, "extra columns");
  check_rejected("t,z1\n0,1,2\n", 1, "missing columns");  // header too short
  check_rejected("0,1,2\n1,abc,2\n", 2, "z1: not a number");
  check_rejected("0,1,2\n1,2,\n", 2, "z2: not a number");
  check_rejected("0,1,2\n1,2,3x\n", 2, "z2: not a number");
  check_rejected("# c\n\n0,1,2\n1,nan,2\n", 4, "z1: not finite");
  check_rejected("0,1,2\ninf,1,2\n", 2, "t: not finite");
  check_rejected("0,1,2\n1,1,2\n1,1,2\n", 3, "t: the time does not increase");
  check_rejected("0,1,2\n1,1,2\n0.5,1,2\n", 3, "t: the time does not increase");
  check_rejected("0,1,2\n1,25,2\n", 2, "z1: outside the stroke [0, 20] mm");
  check_rejected("0,1,-0.5\n", 1, "z2: outside the stroke [0, 20] mm");
  check_rejected("t,z1,z2\n# nothing else\n", 2, "no data rows");
  check_rejected("-1,1,2\n1,1,2\n", 1, "t: outside [0, 1e7] s");
  check_rejected("0,1,2\n1e308,1,2\n", 2, "t: outside [0, 1e7] s");
  check_rejected("0,1,2\n1e-320,1,2\n", 2, "t: step below 1 ms");
  check_rejected("0,1,2\n0.0005,1,2\n", 2, "t: step below 1 ms");
}

TEST_CASE("Trajectory file: a value at exactly the configured stroke loads (no rounding rejection)") {
  // 18 * 1e-3 is one ulp above the double 0.018: a plain comparison in metres rejected full stroke.
  const TempFile file("full.csv", "0,0,0\n1,18,18.0\n");
  const TrajectoryReference reference = TrajectoryReference::load(file.path(), strokes(2, 0.018));
  const auto end = sample_at(reference, 1.0);
  CHECK(end[0].z_m == 0.018);
  CHECK(end[1].z_m <= 0.018);
  const TempFile over("over.csv", "0,0,0\n1,18.001,0\n");
  CHECK_THROWS_WITH(TrajectoryReference::load(over.path(), strokes(2, 0.018)),
                    Catch::Contains("z1: outside the stroke [0, 18] mm"));
}

TEST_CASE("Trajectory file: each column is checked against its own HCS's stroke") {
  const TempFile file("per_hcs.csv", "0,0,0\n1,18,15\n");
  const std::vector<double> stroke_m = {0.020, 0.015};
  CHECK(sample_at(TrajectoryReference::load(file.path(), stroke_m), 1.0)[1].z_m == Approx(0.015));
  const TempFile over("per_hcs_over.csv", "0,0,0\n1,15,18\n");
  CHECK_THROWS_WITH(TrajectoryReference::load(over.path(), stroke_m),
                    Catch::Contains(":2: z2: outside the stroke [0, 15] mm"));
}

TEST_CASE("Trajectory file: a UTF-8 byte-order mark does not swallow the first data row") {
  const TempFile file("bom.csv",
                      "\xEF\xBB\xBF"
                      "0,1,2\n1,3,4\n");
  const TrajectoryReference reference = TrajectoryReference::load(file.path(), strokes(2));
  REQUIRE(reference.times_s().size() == 2);
  CHECK(sample_at(reference, 0.0)[0].z_m == Approx(0.001));
  const TempFile header("bom_header.csv",
                        "\xEF\xBB\xBF"
                        "t,z1,z2\n0,1,2\n1,3,4\n");
  CHECK(TrajectoryReference::load(header.path(), strokes(2)).times_s().size() == 2);
}

TEST_CASE("Trajectory file: a missing file is named") {
  try {
    (void)TrajectoryReference::load("/nonexistent/dir/traj.csv", strokes(5));
    FAIL("no error");
  } catch (const TrajectoryError& error) {
    CHECK(std::string(error.what()).find("/nonexistent/dir/traj.csv") == 0);
  }
}

TEST_CASE("Trajectory file: messages never quote the file's contents") {
  // The daemon loads any file it may read when asked: /etc/passwd's first field must not come back.
  std::string path;
  for (const std::string& secret :
       {std::string("root:x:0:0,s3cret,42\n"), std::string("0,1,2\n1,hunter2,2\n"),
        std::string("0,1,2\n1,5,2\n0.5,1,2\n"), std::string("0,1,2\n1,1234,2\n")}) {
    const std::string message = load_error(secret, path);
    INFO(message);
    for (const char* content : {"root", "s3cret", "hunter2", "0.5", "1234"})
      CHECK(message.find(content) == std::string::npos);
  }
}

TEST_CASE("Trajectory file: only regular files, within the size and time limits") {
  const auto error_of = [](const std::string& path, const FileLimits& limits) -> std::string {
    try {
      (void)TrajectoryReference::load(path, strokes(2), limits);
    } catch (const TrajectoryError& error) {
      return error.what();
    }
    return "loaded";
  };
  const FileLimits defaults;
  // A directory read as a stream used to end in ":0: read error"; a FIFO blocked the reader until a
  // writer came; /dev/zero was read until memory ran out.
  const std::string dir = std::filesystem::temp_directory_path().string();
  CHECK(error_of(dir, defaults) == dir + ": is a directory, not a regular file");
  CHECK(error_of("/dev/zero", defaults) == "/dev/zero: is a character device, not a regular file");
  const std::string fifo = dir + "/rispa-model-" + std::to_string(::getpid()) + "-trajectory.fifo";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  const auto started = std::chrono::steady_clock::now();
  CHECK(error_of(fifo, defaults) == fifo + ": is a FIFO, not a regular file");
  CHECK(std::chrono::steady_clock::now() - started < std::chrono::seconds(1));
  std::filesystem::remove(fifo);
  CHECK(error_of("/nonexistent/dir/traj.csv", defaults) ==
        "/nonexistent/dir/traj.csv: cannot open: No such file or directory");

  std::string rows;
  for (int k = 0; k < 40000; ++k) rows += std::to_string(k) + ",1.000,2.000\n";  // about 600 kB
  const TempFile big("big.csv", rows);
  CHECK(error_of(big.path(), defaults) == "loaded");
  FileLimits small;
  small.max_bytes = 100000;
  CHECK(error_of(big.path(), small) == big.path() + ": is larger than the limit of 100000 bytes");
  // /proc files report size 0: the bytes actually read count as well.
  CHECK_THAT(error_of("/proc/self/maps", FileLimits{16, defaults.max_time}),
             Catch::Contains("larger than the limit of 16 bytes"));
  FileLimits hasty;
  hasty.max_time = std::chrono::milliseconds(0);
  CHECK_THAT(error_of(big.path(), hasty), Catch::Contains("reading took longer than the limit of 0 ms"));
}

TEST_CASE("Trajectory file: a long path is shown bounded") {
  const std::string path = "/nonexistent/" + std::string(5000, 'd') + "/traj.csv";
  try {
    (void)TrajectoryReference::load(path, strokes(2));
    FAIL("no error");
  } catch (const TrajectoryError& error) {
    CHECK(std::string(error.what()).size() < 300);
    CHECK_THAT(error.what(), Catch::StartsWith("/nonexistent/ddd") && Catch::Contains("\u2026: cannot open"));
  }
}

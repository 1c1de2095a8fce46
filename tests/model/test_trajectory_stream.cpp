// The streamed trajectory file: checked whole up front with the reader's messages, then read as needed, equal
// to the file read whole, and failing clearly when the file changes under it.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "../support/temp_file.hpp"
#include "rispa/model/reference.hpp"
#include "rispa/model/reference_stream.hpp"

using namespace rispa::model;
using rispa::testing::TempFile;

namespace {

const std::vector<double> kStrokes(2, 0.020);

// Rows of an irregular wave, uneven steps, turning points and flat stretches (where the slopes are zero).
std::string wave_rows(int rows) {
  std::string text = "t,z1,z2\n# a comment\n\n";
  double t = 0.0;
  for (int k = 0; k < rows; ++k) {
    const double z1 = 10.0 + 8.0 * std::sin(0.37 * t) * std::cos(0.011 * t);
    const double z2 = k % 40 < 10 ? 5.0 : 10.0 + 9.0 * std::sin(1.3 * t);
    char line[96];
    std::snprintf(line, sizeof line, "%.3f,%.4f,%.4f\n", t, z1, z2);
    text += line;
    t += 0.02 + 0.013 * static_cast<double>(k % 7);
  }
  return text;
}

std::string open_error(const std::string& contents, std::string& path) {
  const TempFile file("bad.csv", contents);
  path = file.path();
  try {
    (void)TrajectoryStream::open(file.path(), kStrokes);
  } catch (const TrajectoryError& error) {
    return error.what();
  }
  return "opened";
}

std::string load_error(const std::string& path) {
  try {
    (void)TrajectoryReference::load(path, kStrokes);
  } catch (const TrajectoryError& error) {
    return error.what();
  }
  return "loaded";
}

}  // namespace

TEST_CASE("Trajectory stream: samples the file exactly as the file read whole, in bounded memory") {
  const TempFile file("wave.csv", wave_rows(5000));
  const TrajectoryReference whole = TrajectoryReference::load(file.path(), kStrokes);
  auto stream = TrajectoryStream::open(file.path(), kStrokes);
  CHECK(stream->rows() == 5000);
  CHECK(stream->duration_s() == whole.duration_s());
  std::vector<ReferenceSample> a(2), b(2);
  double worst = 0.0;
  for (double t = -1.0; t < whole.duration_s() + 2.0;
       t += 0.02) {  // the loop's samples, before and after too
    stream->sample(t, a);
    whole.sample(t, b);
    for (std::size_t i = 0; i < 2; ++i) {
      worst = std::max({worst, std::abs(a[i].z_m - b[i].z_m), std::abs(a[i].z_dot_m_s - b[i].z_dot_m_s),
                        std::abs(a[i].z_ddot_m_s2 - b[i].z_ddot_m_s2)});
    }
  }
  CHECK(worst == 0.0);
}

TEST_CASE("Trajectory stream: a broken file is refused up front with the reader's message") {
  std::string path;
  // A bad line at the very end of a long file (hour 3 of a run) is refused before anything is sampled.
  const std::string late = wave_rows(20000) + "9999999,1.0\n";
  const std::string message = open_error(late, path);
  CHECK_THAT(message, Catch::StartsWith(path + ":20004: missing columns"));
  for (const std::string& contents :
       {std::string("0,1,2\n1,1,2\n1,1,2\n"), std::string("0,1,x\n"), std::string("t,z1,z2\n"),
        std::string("0,1,2\n0.0005,1,2\n"), std::string("0,1,25\n"), std::string("0,1,inf\n"),
        std::string("2e7,1,2\n")}) {
    INFO(contents);
    const std::string streamed = open_error(contents, path);
    CHECK(streamed != "opened");
    const TempFile same("same.csv", contents);
    std::string expected = load_error(same.path());
    expected.replace(0, same.path().size(), path);
    CHECK(streamed == expected);
  }
  const std::string empty = open_error("", path);
  CHECK(empty == path + ":0: no data rows");
}

TEST_CASE(
    "Trajectory stream: a file changed in place while it is read is a clear error, a replaced one is not") {
  const std::string rows = wave_rows(40000);  // about 0.8 MB: read in many 64 KB bursts
  const TempFile file("changing.csv", rows);
  auto stream = TrajectoryStream::open(file.path(), kStrokes);
  std::vector<ReferenceSample> out(2);
  stream->sample(10.0, out);
  {
    std::ofstream append(file.path(), std::ios::app);
    append << "99999,1,1\n";
  }
  try {
    for (double t = 10.0; t < stream->duration_s(); t += 0.5) stream->sample(t, out);
    FAIL("no error");
  } catch (const TrajectoryError& error) {
    CHECK_THAT(error.what(), Catch::StartsWith(file.path() + ":") &&
                                 Catch::EndsWith(": the file changed since it was checked"));
  }

  // Replaced by another file (a rename over it): the open file still reads as it was checked.
  const TempFile replaced("replaced.csv", rows);
  auto kept = TrajectoryStream::open(replaced.path(), kStrokes);
  const TempFile other("other.csv", "0,1,1\n5,2,2\n");
  std::filesystem::rename(other.path(), replaced.path());
  const TempFile original("original.csv", rows);
  const TrajectoryReference whole = TrajectoryReference::load(original.path(), kStrokes);
  std::vector<ReferenceSample> expected(2);
  for (double t = 0.0; t < kept->duration_s(); t += 0.5) {
    kept->sample(t, out);
    whole.sample(t, expected);
    CHECK(out[0].z_m == expected[0].z_m);
  }
}

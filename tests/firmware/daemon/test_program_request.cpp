// Programs given as JSON (socket, --program) go through the [program] parser: same keys, same
// limits, errors naming the key.

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <vector>

#include "rispa/config/section_reader.hpp"
#include "rispa/daemon/program_request.hpp"

using rispa::daemon::program_spec_from_json;
using rispa::daemon::ProgramKind;

namespace {

std::string error_of(const char* json_text) {
  try {
    (void)program_spec_from_json(nlohmann::json::parse(json_text), 5, "request");
  } catch (const rispa::config::ConfigError& error) {
    return error.what();
  }
  return "";
}

}  // namespace

TEST_CASE("JSON programs: valid ones", "[daemon][program]") {
  auto spec = program_spec_from_json(
      nlohmann::json::parse(R"({"cmd":"program","type":"regulation","target_mm":[12],"time_s":3})"), 5, "r");
  CHECK(spec.kind == ProgramKind::regulation);
  REQUIRE(spec.target_mm.size() == 5);
  CHECK(spec.target_mm[4] == 12.0);
  CHECK_FALSE(spec.paced);  // finite_time unless asked
  // One number for all HCS, as `rispactl program regulation target_mm=15 time_s=3` sends it.
  spec = program_spec_from_json(nlohmann::json::parse(R"({"type":"regulation","target_mm":15,"time_s":3})"),
                                5, "r");
  CHECK(spec.target_mm == std::vector<double>(5, 15.0));
  spec = program_spec_from_json(
      nlohmann::json::parse(R"({"type":"regulation","target_mm":[1,2,3,4,5],"time_s":3})"), 5, "r");
  CHECK(spec.target_mm == std::vector<double>{1, 2, 3, 4, 5});
  spec = program_spec_from_json(
      nlohmann::json::parse(R"({"type":"regulation","target_mm":[12],"time_s":6,"shape":"paced"})"), 5, "r");
  CHECK(spec.paced);
  spec = program_spec_from_json(
      nlohmann::json::parse(
          R"({"type":"peristalsis","frequency_hz":1,"amplitude_mm":15,"pattern":"symmetric","on_end":"idle","duration_s":10})"),
      5, "r");
  CHECK(spec.kind == ProgramKind::peristalsis);
  CHECK(spec.symmetric);
  CHECK(spec.on_end == rispa::daemon::ProgramEnd::idle);
  CHECK(spec.duration_s == 10.0);
  spec = program_spec_from_json(nlohmann::json::parse(R"({"type":"preset","name":"gastroparesis"})"), 5, "r");
  CHECK(spec.preset == "gastroparesis");
}

TEST_CASE("JSON programs: physiological units beside SI ones", "[daemon][program]") {
  auto spec = program_spec_from_json(
      nlohmann::json::parse(R"({"type":"peristalsis","frequency_cpm":3,"occlusion_pct":40})"), 5, "r");
  CHECK(spec.frequency_hz == Approx(0.05));
  REQUIRE(spec.occlusion_pct);
  CHECK(*spec.occlusion_pct == 40.0);
  spec = program_spec_from_json(
      nlohmann::json::parse(R"({"type":"peristalsis","frequency_hz":0.05,"amplitude_mm":15})"), 5, "r");
  CHECK_FALSE(spec.occlusion_pct);
  CHECK(error_of(R"({"type":"peristalsis","frequency_hz":0.05,"frequency_cpm":3,"amplitude_mm":15})")
            .find("key 'program.frequency_cpm': give frequency_hz or frequency_cpm, not both") !=
        std::string::npos);
  CHECK(error_of(R"({"type":"peristalsis","frequency_cpm":3,"amplitude_mm":15,"occlusion_pct":40})")
            .find("key 'program.occlusion_pct': give amplitude_mm or occlusion_pct, not both") !=
        std::string::npos);
  CHECK(error_of(R"({"type":"peristalsis","frequency_cpm":400,"occlusion_pct":40})")
            .find("key 'program.frequency_cpm': value 400 is out of range") != std::string::npos);
  CHECK(error_of(R"({"type":"peristalsis","frequency_cpm":3,"occlusion_pct":101})")
            .find("key 'program.occlusion_pct'") != std::string::npos);
  CHECK(error_of(R"({"type":"peristalsis","occlusion_pct":40})")
            .find("key 'program.frequency_hz': required key is missing") != std::string::npos);
}

TEST_CASE("JSON programs: every mistake names its key", "[daemon][program]") {
  CHECK(error_of(R"({"type":"peristalsis","frequency_hz":0.5,"amplitude_mm":15,"speed":2})")
            .find("key 'program.speed': unknown key") != std::string::npos);
  CHECK(error_of(R"({"type":"peristalsis","frequency_hz":50,"amplitude_mm":15})")
            .find("key 'program.frequency_hz'") != std::string::npos);
  CHECK(error_of(R"({"type":"regulation","target_mm":[1,2],"time_s":3})").find("key 'program.target_mm'") !=
        std::string::npos);
  CHECK(error_of(R"({"type":"regulation","target_mm":[15]})")
            .find("key 'program.time_s': required key is missing") != std::string::npos);
  CHECK(error_of(R"({"type":"preset","name":"fast"})").find("key 'program.name'") != std::string::npos);
  CHECK(error_of(R"({"type":"regulation","target_mm":[15],"time_s":3,"shape":"slow"})")
            .find("key 'program.shape'") != std::string::npos);
  CHECK(error_of(R"({"type":"dance"})").find("key 'program.type'") != std::string::npos);
  CHECK(error_of(R"({"type":"preset","name":{"a":1}})").find("key 'program.name'") != std::string::npos);
  CHECK(error_of(R"({"type":"regulation","target_mm":["x"],"time_s":3})").find("program.target_mm") !=
        std::string::npos);
  CHECK(error_of(R"({"type":"regulation","target_mm":"x","time_s":3})")
            .find("key 'program.target_mm': expected a number") != std::string::npos);
  CHECK(error_of(R"({"type":"regulation","target_mm":-4,"time_s":3})").find("key 'program.target_mm'") !=
        std::string::npos);
  CHECK(error_of(R"([1,2])").find("expected a JSON object") != std::string::npos);
}

TEST_CASE("JSON programs: numbers beyond int64 and long names are reported as they are, bounded",
          "[daemon][program]") {
  // 2^64 - 1 was converted to int64 as -1: "value -1 is out of range".
  const std::string huge =
      error_of(R"({"type":"peristalsis","frequency_hz":18446744073709551615,"amplitude_mm":5})");
  INFO(huge);
  CHECK(huge.find("key 'program.frequency_hz'") != std::string::npos);
  CHECK(huge.find("value 1.84467e+19 is out of range") != std::string::npos);
  CHECK(huge.find("-1") == std::string::npos);
  CHECK(error_of(R"({"type":"regulation","target_mm":[18446744073709551615],"time_s":1})")
            .find("element 1: value 1.84467e+19 is out of range") != std::string::npos);
  // A key or a choice of a megabyte came back whole.
  const std::string long_key(1 << 20, 'k');
  const std::string unknown =
      error_of((R"({"type":"preset","name":"normal",")" + long_key + R"(":1})").c_str());
  CHECK(unknown.size() < 200);
  CHECK(unknown.find("key 'program.kkkk") != std::string::npos);
  CHECK(unknown.find("\u2026': unknown key") != std::string::npos);
  const std::string choice = error_of((R"({"type":"preset","name":")" + long_key + R"("})").c_str());
  CHECK(choice.size() < 300);
  CHECK(choice.find("is not one of: normal, dumping, gastroparesis, dyspepsia") != std::string::npos);
}

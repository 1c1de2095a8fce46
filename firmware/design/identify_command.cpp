// rispa-design identify: fits each HCS's model from a recorded telemetry CSV (README.md,
// "Identifying the model") and writes the identified-model file the configuration includes.
//
// The record of HCS i: in an identify run (header program.type = "identify", HCS i excited in phase i), the
// running rows of phase i; otherwise the first span of running rows. Either way from the row before it (the
// vented rest the run starts from). The previous model comes from the telemetry header ([model] and the
// regulator lag).

#include <charconv>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "rispa/config/includes.hpp"
#include "rispa/control/identification_report.hpp"
#include "telemetry_table.hpp"

namespace rispa::design {
namespace {

struct IdentifyOptions {
  std::string telemetry_path;
  std::string hcs = "all";
  std::string output_path;
  std::string json_path;
};

std::size_t hcs_columns(const TelemetryTable& header_only, const std::string& path) {
  std::size_t n = 0;
  while (header_only.has_column("meas" + std::to_string(n + 1))) ++n;
  if (n == 0) throw std::runtime_error(path + ": no meas1 column: not a rispad telemetry file");
  return n;
}

// HCS `index`'s previous model from the header: model.hcs<i>.<key>, the lag per HCS or the controller's.
control::RadialModel previous_model(const TelemetryTable& table, std::size_t index) {
  control::RadialModel m;
  const std::string prefix = "model.hcs" + std::to_string(index) + ".";
  for (const model::HcsParameterMember& member : model::kHcsParameterMembers)
    if (const std::optional<double> v = table.header_number(prefix + std::string(member.key)))
      m.hcs.*member.field = *v;
  if (const std::optional<double> lag = table.header_number(prefix + "regulator_lag_s"))
    m.regulator_lag_s = *lag;
  else if (const std::optional<double> controller_lag = table.header_number("controller.regulator_lag_s"))
    m.regulator_lag_s = *controller_lag;
  return m;
}

control::IdentifiedHcs identify_one(const TelemetryTable& table, const std::string& path, std::size_t index) {
  const std::string i = std::to_string(index);
  const bool identify_run = table.header("program.type") == std::optional<std::string>("identify");
  const std::vector<double>& t = table.numbers("t");
  const std::vector<double> no_phase(identify_run ? 0 : table.rows(), 0.0);  // older files lack the column
  const std::vector<double>& phase = identify_run ? table.numbers("phase") : no_phase;
  const std::vector<std::string>& state = table.texts("state");
  const auto selected = [&](std::size_t row) {
    return state[row] == "running" && (!identify_run || phase[row] == static_cast<double>(index));
  };
  std::size_t first = 0;
  while (first < table.rows() && !selected(first)) ++first;
  if (first == table.rows())
    throw std::runtime_error(path + ": no running rows" + (identify_run ? " of phase " + i : std::string()) +
                             " for HCS " + i);
  std::size_t end = first;
  while (end < table.rows() && selected(end)) ++end;
  if (first > 0) --first;  // the vented row before: the rest the record starts from

  control::IdentificationRecord record;
  const std::size_t n = end - first;
  record.sample_period_s = n > 1 ? (t[end - 1] - t[first]) / static_cast<double>(n - 1) : 0.0;
  for (std::size_t row = first; row < end; ++row) {
    if (row > first && std::abs(t[row] - t[row - 1] - record.sample_period_s) > 0.5 * record.sample_period_s)
      throw std::runtime_error(path + ": rows are missing before t = " + std::to_string(t[row]) +
                               " s (identification needs every period)");
    record.command_kpa.push_back(table.numbers("cmd" + i)[row]);
    record.position_mm.push_back(table.numbers("meas" + i)[row]);
  }
  return {index, t[first], t[end - 1], control::identify_hcs(record, previous_model(table, index))};
}

// Beside the daemon's configuration the run used (header config.file), else beside the telemetry.
std::string default_output(const TelemetryTable& table, const std::string& telemetry_path) {
  const std::filesystem::path beside = table.header("config.file").value_or(telemetry_path);
  return (beside.parent_path() / "identified_model.toml").string();
}

int run_identify(const IdentifyOptions& options) {
  const std::string& path = options.telemetry_path;
  const TelemetryTable header_only(path, {}, {});
  const std::size_t hcs_count = hcs_columns(header_only, path);
  std::vector<std::string> numeric{"t"};
  if (header_only.has_column("phase"))
    numeric.emplace_back("phase");
  else if (header_only.header("program.type") == std::optional<std::string>("identify"))
    throw std::runtime_error(path + ": an identify run without a phase column");
  for (std::size_t i = 1; i <= hcs_count; ++i) {
    numeric.push_back("cmd" + std::to_string(i));
    numeric.push_back("meas" + std::to_string(i));
  }
  const TelemetryTable table(path, numeric, {"state"});
  if (const std::optional<double> every = table.header_number("telemetry.every"); every && *every != 1.0)
    throw std::runtime_error(path + ": telemetry.every = " + std::to_string(static_cast<long>(*every)) +
                             ": identification needs every period (every = 1)");
  std::vector<std::size_t> indices;
  if (options.hcs == "all") {
    for (std::size_t i = 1; i <= hcs_count; ++i) indices.push_back(i);
  } else {
    std::size_t index = 0;
    const char* end = options.hcs.data() + options.hcs.size();
    if (std::from_chars(options.hcs.data(), end, index).ptr != end || index < 1 || index > hcs_count)
      throw std::runtime_error("--hcs " + options.hcs.substr(0, 20) + ": expected all or 1.." +
                               std::to_string(hcs_count));
    indices.push_back(index);
  }
  std::vector<control::IdentifiedHcs> fits;
  fits.reserve(indices.size());
  for (const std::size_t index : indices) fits.push_back(identify_one(table, path, index));

  const std::string source = "telemetry " + std::filesystem::absolute(path).lexically_normal().string();
  std::cout << control::identification_text(fits);
  if (!options.json_path.empty()) {
    std::ofstream json(options.json_path);
    json << control::identification_json(fits, source).dump(2) << "\n";
    if (!json) throw std::runtime_error(options.json_path + ": cannot write it");
  }
  for (const control::IdentifiedHcs& h : fits)
    if (!h.fit.ok()) {
      std::cerr << "rispa-design identify: HCS " << h.index << ": " << h.fit.problem << "; nothing written\n";
      return 1;
    }
  const std::string output = options.output_path.empty() ? default_output(table, path) : options.output_path;
  config::write_file_atomically(output, control::identified_model_toml(fits, source, control::utc_now()));
  std::cout << "wrote " << output << "\n";
  // Like `rispactl calibrate sensors`: the default output is included by the configuration the run used
  // (SAVE_CONFIG's way); an --output elsewhere is left for the user to include.
  const std::optional<std::string> config_file = table.header("config.file");
  const std::string entry = std::filesystem::path(output).filename().string();
  if (options.output_path.empty() && config_file && std::filesystem::is_regular_file(*config_file)) {
    const bool added = config::add_include(*config_file, entry);
    std::cout << (added ? "added it to the include list of " : "already included by ") << *config_file
              << "\n";
  } else {
    std::cout << "to use it, add it to the daemon configuration's include list: include = [\"" << entry
              << "\"]\n";
  }
  return 0;
}

}  // namespace

void register_identify_command(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<IdentifyOptions>();
  CLI::App* identify = app.add_subcommand("identify", "fit each HCS's model from a recorded telemetry CSV");
  identify->add_option("--telemetry", options->telemetry_path, "rispad telemetry CSV")->required();
  identify->add_option("--hcs", options->hcs, "N (1-based) or all")->capture_default_str();
  identify->add_option(
      "--output", options->output_path,
      "identified-model file (default: identified_model.toml beside the run's configuration)");
  identify->add_option("--json", options->json_path, "also write the report as JSON here");
  identify->callback([options, &exit_code] {
    try {
      exit_code = run_identify(*options);
    } catch (const std::exception& error) {
      std::cerr << "rispa-design identify: " << error.what() << "\n";
      exit_code = 1;
    }
  });
}

}  // namespace rispa::design

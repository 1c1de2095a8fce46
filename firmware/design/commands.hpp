#pragma once
#include <CLI/CLI.hpp>

namespace rispa::design {

// Each registers one subcommand on `app`; the callback stores its exit code in `exit_code`.
void register_step_command(CLI::App& app, int& exit_code);
void register_riccati_command(CLI::App& app, int& exit_code);
void register_gains_command(CLI::App& app, int& exit_code);
void register_identify_command(CLI::App& app, int& exit_code);

}  // namespace rispa::design

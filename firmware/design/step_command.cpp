#include <iostream>

#include "commands.hpp"

namespace rispa::design {

// Placeholder until its issue lands: refuses loudly rather than pretending.
void register_step_command(CLI::App& app, int& exit_code) {
  app.add_subcommand("step", "not implemented yet")->callback([&exit_code] {
    std::cerr << "rispa-design step: not implemented yet\n";
    exit_code = 1;
  });
}

}  // namespace rispa::design

#include <iostream>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"rispa-design: offline design tools for the RiSPA controller"};
  app.require_subcommand(1);
  int exit_code = 0;
  rispa::design::register_step_command(app, exit_code);
  rispa::design::register_riccati_command(app, exit_code);
  rispa::design::register_gains_command(app, exit_code);
  rispa::design::register_identify_command(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    return app.exit(error) == 0 ? 0 : 2;
  }
  return exit_code;
}

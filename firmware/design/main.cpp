#include <cstdio>
#include <exception>
#include <iostream>

#include "commands.hpp"

namespace {

int run(int argc, char** argv) {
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

}  // namespace

// Whatever a command does not catch ends the program with its message (rather than std::terminate).
int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "rispa-design: %s\n", error.what());
    return 1;
  }
}

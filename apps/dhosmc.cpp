// dhosmc command-line program. Exit codes: 0 ok, 2 bad input, 3 numerical failure, 4 the system
// failed a write (no space, an I/O error; nothing partial left).
#include <cstdio>
#include <exception>

#include "commands.hpp"
#include "dhosmc/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"dhosmc: delayed higher-order sliding mode control"};
  app.set_version_flag("--version", "dhosmc " DHOSMC_VERSION);
  app.require_subcommand(1);
  dhosmc::cli::Action run;
  dhosmc::cli::register_simulate(app, run);
  dhosmc::cli::register_design(app, run);
  dhosmc::cli::register_certify(app, run);
  dhosmc::cli::register_sweep(app, run);
  dhosmc::cli::register_codegen(app, run);
  dhosmc::cli::register_tune(app, run);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    return run ? run() : 0;
  } catch (const dhosmc::InputError& e) {
    std::fprintf(stderr, "dhosmc: error: %s\n", e.what());
    return 2;
  } catch (const dhosmc::NumericalError& e) {
    std::fprintf(stderr, "dhosmc: numerical failure: %s\n", e.what());
    return 3;
  } catch (const dhosmc::IoError& e) {
    std::fprintf(stderr, "dhosmc: I/O error: %s\n", e.what());
    return 4;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dhosmc: internal error: %s\n", e.what());
    return 1;
  }
}

// dhosmc command-line program (subcommands are added per component).
#include <CLI/CLI.hpp>

int main(int argc, char** argv) {
  CLI::App app{"dhosmc: delayed higher-order sliding mode control"};
  app.require_subcommand(1);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  return 0;
}

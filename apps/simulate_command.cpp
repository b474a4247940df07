#include "commands.hpp"

namespace dhosmc::cli {
void register_simulate(CLI::App&, Action&) {}
}  // namespace dhosmc::cli

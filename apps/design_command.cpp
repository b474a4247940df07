#include "commands.hpp"

namespace dhosmc::cli {
void register_design(CLI::App&, Action&) {}
}  // namespace dhosmc::cli

// Each subcommand of the dhosmc program lives in its own file and registers itself here.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace dhosmc::cli {

/// A registered subcommand sets `run` to the action to execute after parsing.
using Action = std::function<int()>;

void register_simulate(CLI::App& app, Action& run);  // simulate_command.cpp
void register_design(CLI::App& app, Action& run);    // design_command.cpp
void register_certify(CLI::App& app, Action& run);   // certify_command.cpp
void register_sweep(CLI::App& app, Action& run);     // sweep_command.cpp
void register_codegen(CLI::App& app, Action& run);   // codegen_command.cpp
void register_tune(CLI::App& app, Action& run);      // tune_command.cpp

}  // namespace dhosmc::cli

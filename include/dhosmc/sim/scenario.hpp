// A scenario: plant, signals, simulation settings and the controllers to compare, as plain data.
#pragma once

#include <string>
#include <vector>

#include "dhosmc/control/factory.hpp"
#include "dhosmc/sim/signals.hpp"
#include "dhosmc/sim/simulator.hpp"

namespace dhosmc {

struct Scenario {
  int order = 0;
  Vector x0;
  SignalSpec signals;
  SimulationSpec simulation;
  std::vector<ControllerSpec> controllers;
};

}  // namespace dhosmc

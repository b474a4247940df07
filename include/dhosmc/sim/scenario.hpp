// A scenario: plant, signals, simulation settings and the controllers to compare, as plain data;
// and the run objects built from it (signal generator, controllers), each failure an InputError
// naming the key.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "dhosmc/control/controller.hpp"
#include "dhosmc/control/factory.hpp"
#include "dhosmc/sim/plant.hpp"
#include "dhosmc/sim/signals.hpp"
#include "dhosmc/sim/simulator.hpp"

namespace dhosmc {

struct Scenario {
  int order = 0;
  Vector x0;
  PlantSpec plant;          ///< [plant] kind and its model (default: the chain of eq. (LS))
  ActuatorSpec actuator;    ///< [actuator], the same for every loop (default: none)
  SensorSpec sensor;        ///< [sensor] (default: exact)
  ReferenceSpec reference;  ///< [reference] (default: none, regulation to 0)
  LoopHardware hardware() const { return {actuator, sensor, reference}; }
  SignalSpec signals;
  SimulationSpec simulation;
  std::vector<ControllerSpec> controllers;
};

/// The checks that need no run object: plant.order, plant.x0 against it, the simulation settings
/// and the controller names (unique file names). Throws InputError naming the key.
void check_scenario(const Scenario& scenario);

/// check_scenario, then builds the signal generator, every controller and a simulator (without
/// running it) and discards them: each failure an InputError naming the key. A caller that runs
/// the scenario builds them once instead (ScenarioRun, dhosmc/analysis/run_scenario.hpp).
void validate_scenario(const Scenario& scenario);

/// The signal generator of the scenario (order, seed); throws InputError naming signals.* keys.
std::unique_ptr<SignalGenerator> make_signal_generator(const Scenario& scenario);

/// Every controller of the scenario, in order; throws InputError naming the controller's table,
/// e.g. `controller[0] "delayed": chi must be > 1`.
std::vector<std::unique_ptr<Controller>> make_controllers(const Scenario& scenario);

}  // namespace dhosmc

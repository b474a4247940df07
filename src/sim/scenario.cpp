// The run objects of a scenario, and the checks of its plain data against plant.order.
#include "dhosmc/sim/scenario.hpp"

#include <algorithm>

#include "dhosmc/error.hpp"

namespace dhosmc {
namespace {

std::string controller_prefix(const Scenario& s, std::size_t i) {
  return "controller[" + std::to_string(i) + "] \"" + s.controllers[i].name + "\": ";
}

bool all_digits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// A controller's name names its output files (<name>.csv, figures).
bool valid_file_name(const std::string& s) {
  if (s.empty() || s.size() > 64 || s[0] == '.' || s[0] == '-' || all_digits(s)) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-' || c == '.';
  });
}

}  // namespace

std::unique_ptr<SignalGenerator> make_signal_generator(const Scenario& s) {
  try {
    return std::make_unique<SignalGenerator>(s.signals, s.order, s.simulation.seed,
                                             s.plant.kind == PlantKind::kLinear);
  } catch (const InputError& e) {
    throw InputError(e.what());
  }
}

std::vector<std::unique_ptr<Controller>> make_controllers(const Scenario& s) {
  std::vector<std::unique_ptr<Controller>> out;
  const auto n = static_cast<Eigen::Index>(s.order);
  const std::string want = std::to_string(n);
  for (std::size_t i = 0; i < s.controllers.size(); ++i) {
    const ControllerSpec& c = s.controllers[i];
    const std::string p = controller_prefix(s, i);
    if (c.K.size() != 0 && c.K.size() != n)
      throw InputError(p + "K has " + std::to_string(c.K.size()) + " entries, expected " + want +
                       " (plant.order)");
    if (c.P.size() != 0 && (c.P.rows() != n || c.P.cols() != n))
      throw InputError(p + "P is " + std::to_string(c.P.rows()) + "x" + std::to_string(c.P.cols()) +
                       ", expected " + want + "x" + want + " (plant.order)");
    if (c.c.size() != 0 && c.c.size() != n)
      throw InputError(p + "c has " + std::to_string(c.c.size()) + " entries, expected " + want +
                       " (plant.order)");
    try {
      out.push_back(make_controller(c, s.simulation.step, s.order));
    } catch (const InputError& e) {
      throw InputError(p + e.what());
    }
  }
  return out;
}

void check_scenario(const Scenario& s) {
  if (s.order < 1 || s.order > kMaxOrder)
    throw InputError("plant.order must be in 1.." + std::to_string(kMaxOrder) + ", got " +
                     std::to_string(s.order));
  if (s.x0.size() != s.order)
    throw InputError("plant.x0 has " + std::to_string(s.x0.size()) + " entries, expected " +
                     std::to_string(s.order) + " (plant.order)");
  if (!s.x0.allFinite()) throw InputError("plant.x0 has a non-finite entry");
  validate(s.plant, s.order);
  try {
    validate(s.simulation);
  } catch (const InputError& e) {
    throw InputError(e.what());
  }
  if (s.controllers.empty()) throw InputError("the scenario has no [[controller]] table");
  for (std::size_t i = 0; i < s.controllers.size(); ++i) {
    const std::string& name = s.controllers[i].name;
    if (!valid_file_name(name) || name == "controls" || name == "metrics" || name == "figures")
      throw InputError(controller_prefix(s, i) +
                       "name must be a file name of letters, digits, '_', '-', '.' (not all "
                       "digits, not starting with '.' or '-', at most 64 characters, not "
                       "\"controls\", \"metrics\" or \"figures\")");
    for (std::size_t j = 0; j < i; ++j)
      if (s.controllers[j].name == name)
        throw InputError(controller_prefix(s, i) + "name \"" + name +
                         "\" is already used by controller[" + std::to_string(j) + "]");
  }
}

void validate_scenario(const Scenario& s) {
  check_scenario(s);
  auto signals = make_signal_generator(s);
  auto controllers = make_controllers(s);
  std::vector<Controller*> loops;
  for (auto& c : controllers) loops.push_back(c.get());
  try {
    Simulator simulator(s.simulation, s.x0, *signals, loops, s.plant, s.hardware());
  } catch (const InputError& e) {
    throw InputError(e.what());
  }
}

}  // namespace dhosmc

// libFuzzer: scenario TOML plus --set overrides (lines "#set key=value"), then a short run.
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "dhosmc/error.hpp"
#include "dhosmc/io/scenario_file.hpp"

using namespace dhosmc;

namespace {
struct Null : Observer {
  void on_sample(int, const Sample&) override {}
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  std::string line, toml;
  std::vector<std::string> overrides;
  while (std::getline(in, line)) {
    if (line.rfind("#set ", 0) == 0)
      overrides.push_back(line.substr(5));
    else
      toml += line + "\n";
  }
  try {
    const ScenarioFile f = read_scenario_text(toml, "/nonexistent/fuzz.toml", overrides);
    const Scenario& s = f.scenario;
    if (step_count(s.simulation) > 2000 || s.controllers.size() > 4 || s.simulation.substeps > 8)
      return 0;  // keep each input fast
    auto signals = make_signal_generator(s);
    auto owned = make_controllers(s);
    std::vector<Controller*> ctrls;
    for (auto& c : owned) ctrls.push_back(c.get());
    Simulator sim(s.simulation, s.x0, *signals, ctrls);
    Null null;
    sim.run(null);
  } catch (const InputError&) {  // bad input (also δ_n ≠ 0 found during the run): reported
  }
  return 0;
}

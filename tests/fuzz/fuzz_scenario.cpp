// libFuzzer: scenario TOML plus --set overrides (lines "#set key=value"), then a short run.
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "dhosmc/analysis/run_scenario.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/io/outputs.hpp"
#include "dhosmc/io/scenario_file.hpp"

using namespace dhosmc;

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
    // As the front-ends do: the plain data checked on reading, the run objects built once.
    const ScenarioFile f =
        read_scenario_text(toml, "/nonexistent/fuzz.toml", overrides, ScenarioChecks::kData);
    const Scenario& s = f.scenario;
    ScenarioRun run(s, metrics_options(f));
    if (step_count(s.simulation) > 2000 || s.controllers.size() > 4 || s.simulation.substeps > 8)
      return 0;  // keep each input fast
    TraceRecorder trace(s, f.output.every);
    run.run(trace);
  } catch (const InputError&) {  // bad input (also δ_n ≠ 0 found during the run): reported
  }
  return 0;
}

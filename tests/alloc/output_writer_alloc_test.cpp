// The simulate pipeline end to end (signals, both ILF controllers, CSV streaming, metrics)
// allocates nothing per sample once the files are open.
#include <gtest/gtest.h>

#include <filesystem>

#include "../test_util.hpp"
#include "counting_malloc.hpp"
#include "dhosmc/io/outputs.hpp"
#include "dhosmc/io/scenario_file.hpp"

namespace dhosmc {
namespace {

TEST(NoAllocation, SimulateWithCsvOutputs) {
  const Scenario sc = load_scenario(std::string(DHOSMC_SOURCE_DIR) + "/examples/paper.toml", {});
  const auto dir = std::filesystem::temp_directory_path() / "dhosmc_alloc_outputs";
  std::filesystem::create_directories(dir);
  SignalGenerator sig(sc.signals, sc.order, sc.simulation.seed);
  std::vector<std::unique_ptr<Controller>> owned;
  std::vector<Controller*> ctrls;
  for (const ControllerSpec& c : sc.controllers) {
    owned.push_back(make_controller(c, sc.simulation.step));
    ctrls.push_back(owned.back().get());
  }
  Simulator sim(sc.simulation, sc.x0, sig, ctrls);
  OutputWriter out(dir, sc);
  for (int k = 0; k < 5; ++k) sim.step(out);
  {
    test::CountingScope scope;
    for (int k = 0; k < 1500; ++k) ASSERT_TRUE(sim.step(out));
    EXPECT_EQ(scope.count(), 0);
  }
  out.close();
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace dhosmc

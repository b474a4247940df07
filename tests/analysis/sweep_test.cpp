// Sweep building blocks: seeds, grid parsing and ordering, spreads, schedule independence.
#include "dhosmc/analysis/sweep.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "../test_util.hpp"
#include "dhosmc/analysis/run_scenario.hpp"
#include "dhosmc/io/scenario_file.hpp"
#include "dhosmc/io/sweep_grid.hpp"

namespace dhosmc {
namespace {

TEST(Sweep, RunSeedsAreDistinctAndDependOnlyOnBaseAndIndex) {
  std::set<std::uint64_t> seen;
  for (int i = 0; i < 1000; ++i) seen.insert(run_seed(1, i));
  EXPECT_EQ(seen.size(), 1000u);
  EXPECT_EQ(run_seed(7, 3), run_seed(7, 3));
  EXPECT_NE(run_seed(7, 3), run_seed(8, 3));
}

TEST(Sweep, GridValuesSplitAtTopLevelCommasOnly) {
  const auto a = parse_grid(R"x(signals.w=["0","0.1*rand()","0"], ["0","0","0"])x");
  EXPECT_EQ(a.key, "signals.w");
  ASSERT_EQ(a.values.size(), 2u);
  EXPECT_EQ(a.values[1], R"(["0","0","0"])");
  const auto b = parse_grid(R"(simulation.method="euler","rk4")");
  EXPECT_EQ(b.values, (std::vector<std::string>{"\"euler\"", "\"rk4\""}));
  EXPECT_THROW(parse_grid("signals.w_scale="), std::runtime_error);
  EXPECT_THROW(parse_grid("signals.w_scale=1,,2"), std::runtime_error);
  EXPECT_THROW(parse_grid("signals.w_scale"), std::runtime_error);
  // A line break inside a TOML array is valid TOML but would split a row of runs.csv.
  EXPECT_THROW(parse_grid("plant.x0=[0.1,\n1,3],[1,1,1]"), std::runtime_error);
  EXPECT_THROW(parse_grid("signals.w_scale=1,\t2"), std::runtime_error);
  EXPECT_THROW(parse_grid("signals.w_sc\x01ale=1"), std::runtime_error);
}

TEST(Sweep, TheIdentityCoversTheBytesOfEveryFileRead) {
  SweepSpec s;
  s.axes = {{"a", {"1", "2"}}};
  const std::vector<SweepSource> files{{"s.toml", "0123"}, {"d.json", "4567"}};
  auto edited = files;
  edited[1].hash = "4568";
  auto moved = files;
  moved[1].path = "../elsewhere/d.json";
  EXPECT_NE(sweep_hash(s, files), sweep_hash(s, edited));
  EXPECT_EQ(sweep_hash(s, files), sweep_hash(s, moved));  // resumable from another directory
  EXPECT_NE(sweep_hash(s, files), sweep_hash(s, {files[0]}));
}

TEST(Sweep, PointsAreRowMajorWithTheLastAxisFastest) {
  SweepSpec s;
  s.axes = {{"a", {"1", "2"}}, {"b", {"x", "y", "z"}}};
  EXPECT_EQ(point_count(s), 6);
  EXPECT_EQ(point_coordinates(s, 0), (std::vector<int>{0, 0}));
  EXPECT_EQ(point_coordinates(s, 2), (std::vector<int>{0, 2}));
  EXPECT_EQ(point_coordinates(s, 4), (std::vector<int>{1, 1}));
}

TEST(Sweep, SpreadIgnoresNaNAndAveragesTheMiddlePair) {
  const double nan = std::nan("");
  const Spread s = spread({4, nan, 1, 3, 2});
  EXPECT_EQ(s.min, 1);
  EXPECT_EQ(s.median, 2.5);
  EXPECT_EQ(s.max, 4);
  EXPECT_EQ(s.count, 4u);
  EXPECT_EQ(spread({5, 1, 9}).median, 5);
  EXPECT_TRUE(std::isnan(spread({nan}).median));
  EXPECT_TRUE(std::isinf(spread({1, INFINITY}).max));
}

// A small scenario: chain of 2 integrators, a linear and an SMC loop, noise from rand().
SweepPoint small_point(double w_scale) {
  SweepPoint p;
  Scenario& s = p.scenario;
  s.order = 2;
  s.x0 = Vector::Constant(2, 1.0);
  s.signals.d = "0.5*sin(3*t)";
  s.signals.w = {"0.01*randn()", "0"};
  s.signals.w_scale = w_scale;
  s.simulation.step = 1e-2;
  s.simulation.duration = 2;
  ControllerSpec lin;
  lin.name = "linear";
  lin.kind = ControllerKind::kLinear;
  lin.K = Vector(2);
  lin.K << -4, -4;
  ControllerSpec smc;
  smc.name = "smc";
  smc.kind = ControllerKind::kSmc;
  smc.k = 2;
  smc.c = Vector::Constant(2, 1.0);
  s.controllers = {lin, smc};
  p.metrics.step = s.simulation.step;
  return p;
}

TEST(Sweep, ResultsDoNotDependOnTheThreadCount) {
  const std::vector<SweepPoint> points{small_point(0.5), small_point(2)};
  const int seeds = 5;
  std::vector<std::int64_t> tasks;
  for (std::int64_t i = 0; i < 10; ++i) tasks.push_back(i);
  auto collect = [&](int threads) {
    std::vector<std::vector<double>> out(10);
    std::atomic<bool> stop{false};
    run_sweep(
        points, seeds, tasks, threads, stop,
        [&](SweepRun&& r) {
          for (const auto& m : r.metrics)
            for (double v : metric_values(m)) out[r.index].push_back(v);
        },
        [] {});
    return out;
  };
  const auto one = collect(1), four = collect(4);
  for (std::size_t i = 0; i < one.size(); ++i) {
    ASSERT_FALSE(one[i].empty());
    for (std::size_t j = 0; j < one[i].size(); ++j)
      EXPECT_TRUE(one[i][j] == four[i][j] || (std::isnan(one[i][j]) && std::isnan(four[i][j])));
  }
  // The same seed gives the same noise at both points: the scale acts on one realization, so the
  // noise-driven spread differs while a worker reused across points changes nothing.
  SweepWorker w;
  const auto a = w.run(points, seeds, 3), b = w.run(points, seeds, 8),
             again = w.run(points, seeds, 3);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.metrics[0].final_norm, again.metrics[0].final_norm);
  EXPECT_NE(a.metrics[0].final_norm, b.metrics[0].final_norm);
}

// Two runs in lockstep (what run_sweep does for consecutive runs of a point) are bit for bit the
// runs alone, for ILF controllers whose norms share a vector.
TEST(Sweep, RunPairIsExactlyTwoRuns) {
  SweepPoint p;
  p.scenario.order = 3;
  p.scenario.x0 = test::paper_x0();
  p.scenario.signals = test::paper_signals();
  p.scenario.simulation.duration = 1.0;
  ControllerSpec d;
  d.name = "delayed-hosmc";
  d.kind = ControllerKind::kDelayedHosmc;
  d.K = test::paper_K();
  d.P = test::paper_P();
  ControllerSpec h = d;
  h.name = "hosmc";
  h.kind = ControllerKind::kHosmc;
  p.scenario.controllers = {d, h};
  p.metrics.step = p.scenario.simulation.step;
  const std::vector<SweepPoint> points{p};
  SweepWorker paired, single;
  const auto [a, b] = paired.run_pair(points, 4, 1, 2);
  for (const SweepRun* r : {&a, &b}) {
    const SweepRun alone = single.run(points, 4, r->index);
    ASSERT_EQ(r->metrics.size(), 2u);
    for (std::size_t c = 0; c < 2; ++c) {
      const auto got = metric_values(r->metrics[c]), want = metric_values(alone.metrics[c]);
      for (std::size_t i = 0; i < got.size(); ++i)
        EXPECT_TRUE(got[i] == want[i] || (std::isnan(got[i]) && std::isnan(want[i])))
            << "run " << r->index << " controller " << c << " metric " << i;
    }
  }
  EXPECT_NE(a.metrics[0].final_norm, b.metrics[0].final_norm);  // two realizations
}

// The points of a χ grid over the delayed law with the ILF law beside it (paper scenario).
std::vector<SweepPoint> chi_points(const std::vector<double>& chis) {
  std::vector<SweepPoint> points;
  for (double chi : chis) {
    SweepPoint p;
    p.scenario.order = 3;
    p.scenario.x0 = test::paper_x0();
    p.scenario.signals = test::paper_signals();
    p.scenario.simulation.duration = 1.0;
    ControllerSpec d;
    d.name = "delayed";
    d.kind = ControllerKind::kDelayedHosmc;
    d.K = test::paper_K();
    d.P = test::paper_P();
    d.chi = chi;
    ControllerSpec h = d;
    h.name = "hosmc";
    h.kind = ControllerKind::kHosmc;
    p.scenario.controllers = {h, d};  // the shared one first: the merge keeps the order
    p.metrics.step = p.scenario.simulation.step;
    points.push_back(p);
  }
  return points;
}

std::vector<SweepRun> sweep_all(const std::vector<SweepPoint>& points, int seeds,
                                const std::vector<std::int64_t>& tasks, int threads,
                                const std::vector<char>& shared) {
  std::vector<SweepRun> out(points.size() * static_cast<std::size_t>(seeds));
  std::atomic<bool> stop{false};
  run_sweep(
      points, seeds, tasks, threads, stop,
      [&](SweepRun&& r) { out[static_cast<std::size_t>(r.index)] = std::move(r); }, [] {}, 0.1,
      shared);
  return out;
}

void expect_same_runs(const SweepRun& got, const SweepRun& want) {
  EXPECT_EQ(got.index, want.index);
  EXPECT_EQ(got.point, want.point);
  EXPECT_EQ(got.seed, want.seed);
  ASSERT_EQ(got.metrics.size(), want.metrics.size());
  ASSERT_EQ(got.status.size(), want.status.size());
  for (std::size_t c = 0; c < got.metrics.size(); ++c) {
    const auto g = metric_values(got.metrics[c]), w = metric_values(want.metrics[c]);
    ASSERT_EQ(g.size(), w.size());
    for (std::size_t i = 0; i < g.size(); ++i)  // bit for bit (NaN where NaN)
      EXPECT_TRUE(g[i] == w[i] || (std::isnan(g[i]) && std::isnan(w[i])))
          << "run " << got.index << " controller " << c << " metric " << i;
    EXPECT_EQ(got.status[c].diverged, want.status[c].diverged);
    EXPECT_EQ(got.status[c].time, want.status[c].time);
  }
}

// A controller the grid does not touch, run once per seed and copied to every point, gives the
// rows of the per-point run (which simulates it at every point beside the touched one).
TEST(Sweep, AnUntouchedControllerRunOncePerSeedGivesThePerPointRows) {
  const auto points = chi_points({1.02, 1.1, 1.5});
  const int seeds = 3;
  std::vector<std::int64_t> all;
  for (std::int64_t i = 0; i < 9; ++i) all.push_back(i);
  const auto per_point = sweep_all(points, seeds, all, 1, {});
  for (int threads : {1, 3}) {
    const auto shared = sweep_all(points, seeds, all, threads, {1, 0});
    for (std::size_t i = 0; i < all.size(); ++i) expect_same_runs(shared[i], per_point[i]);
  }
  // The touched controller does change with χ, the realizations with the seed.
  EXPECT_NE(per_point[0].metrics[1].chattering, per_point[6].metrics[1].chattering);
  EXPECT_NE(per_point[0].metrics[0].final_norm, per_point[1].metrics[0].final_norm);
  // A resumed subset (seed 1 of no point left): only the tasks given reach on_run.
  const std::vector<std::int64_t> some{0, 2, 5, 6};
  const auto part = sweep_all(points, seeds, some, 2, {1, 0});
  for (const std::int64_t t : some) expect_same_runs(part[t], per_point[t]);
  EXPECT_TRUE(part[1].metrics.empty());
}

// The shared controller really is simulated at point 0 only: had it differed at point 1 (which
// the grid never does to it), point 1 would still show point 0's run.
TEST(Sweep, TheSharedControllerIsSimulatedAtTheFirstPointOnly) {
  auto points = chi_points({1.1, 1.5});
  points[1].scenario.controllers[0].u_max = 20;  // saturates
  const std::vector<std::int64_t> all{0, 1, 2, 3};
  const auto per_point = sweep_all(points, 2, all, 1, {});
  const auto shared = sweep_all(points, 2, all, 1, {1, 0});
  EXPECT_NE(per_point[2].metrics[0].max_abs_u, per_point[0].metrics[0].max_abs_u);
  EXPECT_EQ(shared[2].metrics[0].max_abs_u, per_point[0].metrics[0].max_abs_u);
  EXPECT_EQ(shared[3].metrics[0].max_abs_u, per_point[1].metrics[0].max_abs_u);
  EXPECT_EQ(shared[2].metrics[1].chattering, per_point[2].metrics[1].chattering);
}

TEST(Sweep, SharedControllersAreThoseNoAxisNames) {
  const Scenario base = small_point(1).scenario;  // "linear", "smc"
  SweepSpec s;
  EXPECT_TRUE(shared_controllers(s, base).empty());  // one point
  s.axes = {{"controller.smc.k", {"1", "2"}}};
  EXPECT_EQ(shared_controllers(s, base), (std::vector<char>{1, 0}));
  s.axes = {{"controller.0.K", {"[-1, -1]"}}};
  EXPECT_EQ(shared_controllers(s, base), (std::vector<char>{0, 1}));
  s.axes.push_back({"controller.smc.observer.L", {"[1, 1]"}});
  EXPECT_EQ(shared_controllers(s, base), (std::vector<char>{0, 0}));
  // Any other key may change every loop: nothing shared.
  s.axes = {{"controller.smc.k", {"1", "2"}}, {"signals.w_scale", {"1", "2"}}};
  EXPECT_TRUE(shared_controllers(s, base).empty());
  s.axes = {{"controller.nosuch.k", {"1"}}};
  EXPECT_TRUE(shared_controllers(s, base).empty());
}

// controller.*.KEY sets KEY on every controller whose kind has it, and on no other.
TEST(Sweep, AStarSelectorAddressesEveryControllerWithTheKey) {
  const std::string paper = std::string(DHOSMC_SOURCE_DIR) + "/examples/paper.toml";
  SweepSpec spec;
  spec.scenario_path = paper;
  spec.axes = {{"controller.*.K", {"[-300, -90, -12]"}}, {"controller.*.chi", {"1.7"}}};
  const auto points = load_sweep_points(spec);
  ASSERT_EQ(points.size(), 1u);
  const auto& c = points[0].scenario.controllers;  // delayed (delayed-hosmc), hosmc
  ASSERT_EQ(c.size(), 2u);
  for (const auto& spec_c : c) {
    EXPECT_EQ(spec_c.K[0], -300);
    EXPECT_EQ(spec_c.K[2], -12);
  }
  EXPECT_EQ(c[0].chi, 1.7);
  const Scenario file = read_scenario_file(paper, {}).scenario;
  EXPECT_EQ(file.controllers[0].chi, 1.1);  // the file's value, replaced
  // chi is a delayed-hosmc key: the ILF law is not on the grid, so it is shared; K touches both.
  SweepSpec chi_only = spec;
  chi_only.axes = {{"controller.*.chi", {"1.1", "1.5"}}};
  EXPECT_EQ(shared_controllers(chi_only, file), (std::vector<char>{0, 1}));
  EXPECT_EQ(shared_controllers(spec, file), (std::vector<char>{0, 0}));
  // A key no controller has: an error naming the key, at read time.
  spec.axes = {{"controller.*.alpha", {"1"}}};
  try {
    load_sweep_points(spec);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no controller has the key 'alpha'"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(read_scenario_file(paper, {"controller.*.chii=1"}), InputError);
  const Scenario v = read_scenario_file(paper, {"controller.*.v_min=0.2"}).scenario;
  EXPECT_EQ(v.controllers[1].v_min, 0.2);  // hosmc only: the delayed law has no v_min
}

// A controller whose structure comes from the plant's order (quasi-continuous without β: r = n)
// is built for the scenario's order in a sweep, exactly as `simulate` builds it.
TEST(Sweep, ControllersAreBuiltForThePlantOrder) {
  SweepPoint p = small_point(1.0);
  ControllerSpec qc;
  qc.name = "quasi-continuous";
  qc.kind = ControllerKind::kQuasiContinuous;
  qc.alpha = 5;
  p.scenario.controllers = {qc};
  const std::vector<SweepPoint> points{p};
  SweepWorker w;
  const SweepRun r = w.run(points, 2, 1);
  Scenario alone = p.scenario;
  alone.simulation.seed = r.seed;
  const RunResult direct = ScenarioRun(alone, p.metrics).run();
  ASSERT_EQ(r.metrics.size(), 1u);
  const auto a = metric_values(r.metrics[0]), b = metric_values(direct.metrics[0]);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    EXPECT_TRUE(a[i] == b[i] || (std::isnan(a[i]) && std::isnan(b[i]))) << i;
}

}  // namespace
}  // namespace dhosmc

// OutputWriter: CSV layout and bit-exact round trip of every printed value.
#include "dhosmc/io/outputs.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>

#include "../io/test_util.hpp"
#include "dhosmc/analysis/run_scenario.hpp"

namespace dhosmc {
namespace {

using testing::fresh_dir;
using testing::read_csv;

// Forwards to the writer and records every sample.
struct RecordingTee final : Observer {
  explicit RecordingTee(OutputWriter& w) : writer(w) {}
  void on_sample(int loop, const Sample& s) override {
    writer.on_sample(loop, s);
    std::vector<double> row{s.t};
    for (int i = 0; i < s.x.size(); ++i) row.push_back(s.x[i]);
    for (int i = 0; i < s.y.size(); ++i) row.push_back(s.y[i]);
    row.insert(row.end(), {s.u, s.d, s.V, s.psi});
    rows[loop].push_back(row);
  }
  OutputWriter& writer;
  std::vector<std::vector<double>> rows[2];
};

bool same_bits(double a, double b) {
  if (std::isnan(a) && std::isnan(b)) return true;
  return std::memcmp(&a, &b, sizeof a) == 0;
}

Scenario short_paper(double duration) {
  Scenario s = load_scenario(std::string(DHOSMC_SOURCE_DIR) + "/examples/paper.toml", {});
  s.simulation.duration = duration;
  return s;
}

// Runs the scenario's two loops through the metrics into a writer (and a recording tee) in `dir`,
// as `dhosmc simulate` does.
struct Recorded {
  std::unique_ptr<OutputWriter> writer;
  std::unique_ptr<RecordingTee> tee;
  std::vector<RunMetrics> metrics;
};

Recorded run(const Scenario& s, const std::filesystem::path& dir, int every) {
  auto signals = make_signal_generator(s);
  auto controllers = make_controllers(s);
  std::vector<Controller*> loops{controllers[0].get(), controllers[1].get()};
  Recorded r;
  r.writer = std::make_unique<OutputWriter>(dir, s, every);
  r.tee = std::make_unique<RecordingTee>(*r.writer);
  MetricsSink metrics(s, {}, r.tee.get());
  Simulator sim(s.simulation, s.x0, *signals, loops);
  sim.run(metrics);
  r.writer->close();
  r.metrics = metrics.metrics();
  return r;
}

TEST(OutputWriter, ValuesParseBackBitExactly) {
  const auto dir = fresh_dir("");
  const Scenario s = short_paper(0.5);
  const Recorded r = run(s, dir, 1);
  for (int loop = 0; loop < 2; ++loop) {
    const auto rows = read_csv(dir / (s.controllers[loop].name + ".csv"));
    ASSERT_EQ(rows.size(), 1u + 101u);
    EXPECT_EQ(rows[0], (std::vector<std::string>{"t", "x1", "x2", "x3", "y1", "y2", "y3", "u", "d",
                                                 "V", "Psi"}));
    ASSERT_EQ(r.tee->rows[loop].size(), 101u);
    for (std::size_t k = 0; k < 101; ++k) {
      ASSERT_EQ(rows[k + 1].size(), 11u);
      for (std::size_t j = 0; j < 11; ++j) {
        const double parsed = std::strtod(rows[k + 1][j].c_str(), nullptr);
        ASSERT_TRUE(same_bits(parsed, r.tee->rows[loop][k][j]))
            << "row " << k << " column " << j << ": " << rows[k + 1][j];
      }
    }
  }
  const auto& m = r.metrics;
  EXPECT_EQ(m[0].samples, 101);
  EXPECT_EQ(m[0].ultimate.size(), 3);
}

TEST(OutputWriter, EveryKthSample) {
  const auto dir = fresh_dir("");
  const Scenario s = short_paper(0.5);
  const Recorded r = run(s, dir, 10);
  const auto rows = read_csv(dir / "delayed.csv");
  ASSERT_EQ(rows.size(), 1u + 11u);  // samples 0, 10, …, 100
  EXPECT_EQ(std::strtod(rows[2][0].c_str(), nullptr), 10 * 5e-3);
  EXPECT_EQ(r.metrics[0].samples, 101);  // the metrics see every sample
}

TEST(OutputWriter, HosmcHasNoPsi) {
  const auto dir = fresh_dir("");
  const Scenario s = short_paper(0.05);
  const Recorded r = run(s, dir, 1);
  const auto rows = read_csv(dir / "hosmc.csv");
  EXPECT_TRUE(std::isnan(std::strtod(rows[1][10].c_str(), nullptr)));
  EXPECT_TRUE(std::isfinite(std::strtod(rows[1][9].c_str(), nullptr)));
}

// The split's sup, by hand: three samples of a third-order plant, one without a split (another
// plant's), one with a NaN β d (a diverging sample: no sup may become NaN); forwarded to `next`.
TEST(SignalSplitSink, SupOfEachPartOverTheSamples) {
  Scenario s = short_paper(0.05);
  struct Count final : Observer {
    int n = 0;
    void on_sample(int, const Sample&) override { ++n; }
  } next;
  SignalSplitSink sink(s, &next);
  StateVector x = StateVector::Zero(3), dz(3);
  auto sample = [&](double beta_d, double a, double b, double c, bool split) {
    dz << a, b, c;
    Sample smp{0.0, x, x, 0.0, 0.0, 0.0, 0.0};
    smp.beta_d = beta_d;
    if (split) smp.delta_chain = &dz;
    sink.on_sample(1, smp);
  };
  sample(-2.0, 0.5, -0.25, 1.0, true);
  sample(1.5, -0.75, 0.125, -3.0, true);
  sample(9.0, 9.0, 9.0, 9.0, false);
  sample(std::nan(""), 0.0, 0.0, 0.0, true);
  EXPECT_EQ(next.n, 4);
  const SignalSplit& sp = sink.splits()[1];
  EXPECT_EQ(sp.samples, 3);
  EXPECT_EQ(sp.beta_d, 2.0);
  EXPECT_EQ(sp.matched_delta, 3.0);
  EXPECT_EQ(sp.mismatched, (std::vector<double>{0.75, 0.25}));
  EXPECT_EQ(sink.splits()[0].samples, 0);
  const std::string text = signal_split_text(s, sink.splits());
  EXPECT_EQ(text.find("delayed"), std::string::npos);  // loop 0 has no split
  EXPECT_NE(text.find("hosmc" + std::string(12, ' ') + "matched 2 + 3, mismatched [0.75, 0.25]\n"),
            std::string::npos)
      << text;
  EXPECT_EQ(signal_split_text(s, SignalSplitSink(s).splits()), "");
}

}  // namespace
}  // namespace dhosmc

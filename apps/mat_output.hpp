// dhosmc simulate --format mat: every sample of every loop in DIR/simulation.mat (MATLAB 5 format,
// written with libmatio; readable by MATLAB, Octave and scipy.io.loadmat).
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "dhosmc/analysis/metrics.hpp"
#include "dhosmc/io/scenario_file.hpp"
#include "dhosmc/sim/simulator.hpp"

namespace dhosmc::cli {

/// True when the program was built with libmatio.
bool mat_available();

/// The most a --format mat run may collect in memory (docs/limits.md): 256 MiB.
inline constexpr std::uint64_t kMaxMatBytes = std::uint64_t{256} << 20;

/// Bytes a MatCollector holds at the end of a run: rows (samples / every + 1) × (2n + 5) doubles
/// per controller.
std::uint64_t mat_collected_bytes(const Scenario& scenario, int every);

/// Collects the samples (every k-th, none with a non-finite control, as the CSV files) and the
/// metrics of every loop; write() stores the struct array `controllers` (fields name, kind, t,
/// x, y, u, d, V, Psi; t… are N×1, x and y N×n) and the scalars order, step, duration, seed.
class MatCollector final : public Observer {
 public:
  MatCollector(const Scenario& scenario, int every, const MetricsOptions& options);
  void on_sample(int loop, const Sample& s) override;
  std::vector<RunMetrics> metrics() const;
  /// Throws IoError naming the file if libmatio fails or the file is shorter than its data.
  void write(const std::filesystem::path& file) const;

 private:
  struct Loop {
    std::vector<double> t, x, y, u, d, V, psi;
    std::int64_t count = 0;
  };
  const Scenario& scenario_;
  int n_, every_;
  std::vector<Loop> loops_;
  std::vector<MetricsAccumulator> metrics_;
};

}  // namespace dhosmc::cli

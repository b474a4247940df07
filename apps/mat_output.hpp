// dhosmc simulate --format mat: every sample of every loop in DIR/simulation.mat (MATLAB 5 format,
// written with libmatio; readable by MATLAB, Octave and scipy.io.loadmat).
#pragma once

#include <cstdint>
#include <filesystem>

#include "dhosmc/analysis/run_scenario.hpp"
#include "dhosmc/io/scenario_file.hpp"

namespace dhosmc::cli {

/// True when the program was built with libmatio.
bool mat_available();

/// The most a --format mat run may collect in memory (docs/limits.md): 256 MiB.
inline constexpr std::uint64_t kMaxMatBytes = std::uint64_t{256} << 20;

/// Bytes a TraceRecorder holds at the end of a run: rows (samples / every + 1) × (2n + 5) doubles
/// per controller, n more with an observer (x̂).
std::uint64_t mat_collected_bytes(const Scenario& scenario, int every);

/// Stores the traces of `recorder` (the samples of `dhosmc simulate`'s CSV files) in `file`: the
/// struct array `controllers` (fields name, kind, t, x, y, u, d, V, Psi, and xhat when a
/// controller has an observer — [] for those without; t… are N×1, x, y and xhat N×n) and the
/// scalars order, step, duration, seed. Throws IoError naming the file if libmatio fails or the
/// file is shorter than its data.
void write_simulation_mat(const std::filesystem::path& file, const Scenario& scenario,
                          const TraceRecorder& recorder);

}  // namespace dhosmc::cli

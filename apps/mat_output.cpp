#include "mat_output.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "dhosmc/error.hpp"
#include "dhosmc/io/files.hpp"

#ifdef DHOSMC_WITH_MATIO
#include <matio.h>
#endif

namespace dhosmc::cli {

#ifdef DHOSMC_WITH_MATIO
bool mat_available() {
  return true;
}
#else
bool mat_available() {
  return false;
}
#endif

std::uint64_t mat_collected_bytes(const Scenario& s, int every) {
  const auto rows = static_cast<std::uint64_t>(step_count(s.simulation) / std::max(1, every) + 1);
  std::uint64_t columns = 0;
  for (const auto& c : s.controllers)
    columns += static_cast<std::uint64_t>(2 * s.order + 5 +
                                          (c.observer.kind == ObserverKind::kNone ? 0 : s.order) +
                                          (s.reference.r.empty() ? 0 : s.order));
  return rows * columns * sizeof(double);
}

#ifdef DHOSMC_WITH_MATIO
namespace {

/// A rows×cols double matrix from column-major data (matio copies it with MAT_F_DONT_COPY_DATA
/// unset).
matvar_t* doubles(const char* name, std::size_t rows, std::size_t cols, const double* data) {
  std::size_t dims[2] = {rows, cols};
  return Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, const_cast<double*>(data), 0);
}

matvar_t* text(const char* name, const std::string& s) {
  std::size_t dims[2] = {1, s.size()};
  return Mat_VarCreate(name, MAT_C_CHAR, MAT_T_UINT8, 2, dims, const_cast<char*>(s.data()), 0);
}

/// N×n column-major from row-major samples.
std::vector<double> columns(const std::vector<double>& rows, int n) {
  const std::size_t N = rows.size() / n;
  std::vector<double> out(rows.size());
  for (std::size_t r = 0; r < N; ++r)
    for (int c = 0; c < n; ++c) out[c * N + r] = rows[r * n + c];
  return out;
}

}  // namespace

void write_simulation_mat(const std::filesystem::path& file, const Scenario& scenario,
                          const TraceRecorder& recorder) {
  const int injected = fault_errno("mat");
  auto failed = [&](const char* what) {
    // libmatio reports no reason; errno is the last system call's, when it failed at all.
    const int err = injected;
    return IoError("cannot write " + file.string() + ": libmatio failed to " + what +
                   (err     ? std::string(" (") + std::strerror(err) + ")"
                    : errno ? std::string(" (") + std::strerror(errno) + ")"
                            : ""));
  };
  errno = 0;
  mat_t* mat = Mat_CreateVer(file.c_str(), "dhosmc simulate", MAT_FT_MAT5);
  if (mat == nullptr) throw failed("create it");
  bool ok = injected == 0;
  auto put = [&](matvar_t* v) {
    ok = ok && v != nullptr && Mat_VarWrite(mat, v, MAT_COMPRESSION_NONE) == 0;
    if (v) Mat_VarFree(v);
  };
  const int n = recorder.order();
  const auto& traces = recorder.traces();
  const double order = n, step = scenario.simulation.step, duration = scenario.simulation.duration,
               seed = static_cast<double>(scenario.simulation.seed);
  put(doubles("order", 1, 1, &order));
  put(doubles("step", 1, 1, &step));
  put(doubles("duration", 1, 1, &duration));
  put(doubles("seed", 1, 1, &seed));
  // xhat only when a loop has an observer: the file of a state-feedback scenario stays as it was.
  bool estimates = false;
  for (const Trace& tr : traces) estimates = estimates || tr.has_observer;
  // x_ref only with a [reference], likewise.
  const bool reference = !scenario.reference.r.empty();
  const char* fields[] = {"name", "kind", "t",   "x",    "y",     "u",
                          "d",    "V",    "Psi", "xhat", "x_ref", nullptr};
  if (!estimates) {
    fields[9] = fields[10];
    fields[10] = nullptr;
  }
  if (!reference) fields[estimates ? 10 : 9] = nullptr;
  std::size_t dims[2] = {1, traces.size()};
  matvar_t* s = Mat_VarCreateStruct2("controllers", 2, dims, fields);
  ok = ok && s != nullptr;
  // A field matio could not create (no memory) fails the file: never a struct with holes.
  auto field = [&](std::size_t i, const char* name, matvar_t* v) {
    if (v == nullptr) {
      ok = false;
      return;
    }
    Mat_VarSetStructFieldByName(s, name, i, v);
  };
  for (std::size_t i = 0; s && i < traces.size(); ++i) {
    const Trace& l = traces[i];
    const std::size_t N = l.t.size();
    const auto x = columns(l.x, n), y = columns(l.y, n);
    field(i, "name", text(nullptr, scenario.controllers[i].name));
    field(i, "kind", text(nullptr, kind_name(scenario.controllers[i])));
    field(i, "t", doubles(nullptr, N, 1, l.t.data()));
    field(i, "x", doubles(nullptr, N, n, x.data()));
    field(i, "y", doubles(nullptr, N, n, y.data()));
    field(i, "u", doubles(nullptr, N, 1, l.u.data()));
    field(i, "d", doubles(nullptr, N, 1, l.d.data()));
    field(i, "V", doubles(nullptr, N, 1, l.V.data()));
    field(i, "Psi", doubles(nullptr, N, 1, l.psi.data()));
    if (estimates) {
      const auto xhat = columns(l.xhat, n);
      field(i, "xhat",
            l.has_observer ? doubles(nullptr, N, n, xhat.data()) : doubles(nullptr, 0, 0, nullptr));
    }
    if (reference) {
      const auto x_ref = columns(l.x_ref, n);
      field(i, "x_ref", doubles(nullptr, N, n, x_ref.data()));
    }
  }
  put(s);
  const bool closed = Mat_Close(mat) == 0;
  if (!ok || !closed) throw failed(closed ? "write a variable" : "close it");
  // Every double must be in the file (uncompressed): a shorter file lost data.
  std::uint64_t values = 0;
  for (const Trace& l : traces)
    values += l.t.size() + l.x.size() + l.y.size() + l.u.size() + l.d.size() + l.V.size() +
              l.psi.size() + l.xhat.size() + l.x_ref.size();
  std::error_code ec;
  const auto size = std::filesystem::file_size(file, ec);
  if (ec || size < values * sizeof(double))
    throw IoError("cannot write " + file.string() + ": it holds " + std::to_string(size) +
                  " bytes, less than its " + std::to_string(values * sizeof(double)) +
                  " bytes of data");
}
#else
void write_simulation_mat(const std::filesystem::path&, const Scenario&, const TraceRecorder&) {
  throw InputError("--format mat: this dhosmc was built without libmatio");
}
#endif

}  // namespace dhosmc::cli

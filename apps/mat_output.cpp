#include "mat_output.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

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
  return rows * static_cast<std::uint64_t>(2 * s.order + 5) * sizeof(double) * s.controllers.size();
}

MatCollector::MatCollector(const Scenario& s, int every, const MetricsOptions& options)
    : scenario_(s), n_(s.order), every_(every < 1 ? 1 : every), loops_(s.controllers.size()) {
  for (std::size_t i = 0; i < loops_.size(); ++i)
    metrics_.emplace_back(n_, 0.5 * s.simulation.duration, options);
}

void MatCollector::on_sample(int loop, const Sample& s) {
  if (!std::isfinite(s.u)) return;  // the diverging sample, as in the CSV files
  metrics_[loop].add(s.t, s.x, s.u, s.d);
  Loop& l = loops_[loop];
  if (l.count++ % every_ != 0) return;
  l.t.push_back(s.t);
  l.x.insert(l.x.end(), s.x.data(), s.x.data() + n_);
  l.y.insert(l.y.end(), s.y.data(), s.y.data() + n_);
  l.u.push_back(s.u), l.d.push_back(s.d), l.V.push_back(s.V), l.psi.push_back(s.psi);
}

std::vector<RunMetrics> MatCollector::metrics() const {
  std::vector<RunMetrics> out;
  for (const auto& m : metrics_) out.push_back(m.result());
  return out;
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

void MatCollector::write(const std::filesystem::path& file) const {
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
  const double order = n_, step = scenario_.simulation.step,
               duration = scenario_.simulation.duration,
               seed = static_cast<double>(scenario_.simulation.seed);
  put(doubles("order", 1, 1, &order));
  put(doubles("step", 1, 1, &step));
  put(doubles("duration", 1, 1, &duration));
  put(doubles("seed", 1, 1, &seed));
  const char* fields[] = {"name", "kind", "t", "x", "y", "u", "d", "V", "Psi", nullptr};
  std::size_t dims[2] = {1, loops_.size()};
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
  for (std::size_t i = 0; s && i < loops_.size(); ++i) {
    const Loop& l = loops_[i];
    const std::size_t N = l.t.size();
    const auto x = columns(l.x, n_), y = columns(l.y, n_);
    field(i, "name", text(nullptr, scenario_.controllers[i].name));
    field(i, "kind", text(nullptr, std::string(to_string(scenario_.controllers[i].kind))));
    field(i, "t", doubles(nullptr, N, 1, l.t.data()));
    field(i, "x", doubles(nullptr, N, n_, x.data()));
    field(i, "y", doubles(nullptr, N, n_, y.data()));
    field(i, "u", doubles(nullptr, N, 1, l.u.data()));
    field(i, "d", doubles(nullptr, N, 1, l.d.data()));
    field(i, "V", doubles(nullptr, N, 1, l.V.data()));
    field(i, "Psi", doubles(nullptr, N, 1, l.psi.data()));
  }
  put(s);
  const bool closed = Mat_Close(mat) == 0;
  if (!ok || !closed) throw failed(closed ? "write a variable" : "close it");
  // Every double must be in the file (uncompressed): a shorter file lost data.
  std::uint64_t values = 0;
  for (const Loop& l : loops_)
    values +=
        l.t.size() + l.x.size() + l.y.size() + l.u.size() + l.d.size() + l.V.size() + l.psi.size();
  std::error_code ec;
  const auto size = std::filesystem::file_size(file, ec);
  if (ec || size < values * sizeof(double))
    throw IoError("cannot write " + file.string() + ": it holds " + std::to_string(size) +
                  " bytes, less than its " + std::to_string(values * sizeof(double)) +
                  " bytes of data");
}
#else
void MatCollector::write(const std::filesystem::path&) const {
  throw InputError("--format mat: this dhosmc was built without libmatio");
}
#endif

}  // namespace dhosmc::cli

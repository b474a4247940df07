#include "mat_output.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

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
  mat_t* mat = Mat_CreateVer(file.c_str(), "dhosmc simulate", MAT_FT_MAT5);
  if (mat == nullptr) throw std::runtime_error("cannot create " + file.string());
  bool ok = true;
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
  for (std::size_t i = 0; s && i < loops_.size(); ++i) {
    const Loop& l = loops_[i];
    const std::size_t N = l.t.size();
    const auto x = columns(l.x, n_), y = columns(l.y, n_);
    Mat_VarSetStructFieldByName(s, "name", i, text(nullptr, scenario_.controllers[i].name));
    Mat_VarSetStructFieldByName(s, "kind", i, text(nullptr, scenario_.controllers[i].kind));
    Mat_VarSetStructFieldByName(s, "t", i, doubles(nullptr, N, 1, l.t.data()));
    Mat_VarSetStructFieldByName(s, "x", i, doubles(nullptr, N, n_, x.data()));
    Mat_VarSetStructFieldByName(s, "y", i, doubles(nullptr, N, n_, y.data()));
    Mat_VarSetStructFieldByName(s, "u", i, doubles(nullptr, N, 1, l.u.data()));
    Mat_VarSetStructFieldByName(s, "d", i, doubles(nullptr, N, 1, l.d.data()));
    Mat_VarSetStructFieldByName(s, "V", i, doubles(nullptr, N, 1, l.V.data()));
    Mat_VarSetStructFieldByName(s, "Psi", i, doubles(nullptr, N, 1, l.psi.data()));
  }
  put(s);
  if (Mat_Close(mat) != 0 || !ok) throw std::runtime_error("cannot write " + file.string());
}
#else
void MatCollector::write(const std::filesystem::path&) const {
  throw std::runtime_error("this dhosmc was built without libmatio");
}
#endif

}  // namespace dhosmc::cli

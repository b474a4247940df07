// MEX gateway of dhosmc for Octave and MATLAB (plain MEX API): one entry point dispatching on its
// first argument; the dhosmc_*.m functions next to it are the documented interface.
//   V = dhosmc_mex('norm', P, Y)                        Y: n-vector or m×n (one point per row)
//   D = dhosmc_mex('design_homogeneous', n, rho)
//   D = dhosmc_mex('design_lmi', n, rho1, rho2, Delta[, objective])
//   R = dhosmc_mex('simulate', file[, overrides])       overrides: cell array of 'key=value'
//   R = dhosmc_mex('control', kind, params, T, Y)       a fresh controller over samples T, Y
//   id = dhosmc_mex('controller_new', kind, params)    a held controller (dhosmc_controller.m);
//   [u, V, psi, status] = dhosmc_mex('controller_step', id, t, y), also controller_reset, controller_info,
//   controller_delete (id) and controller_count (how many are held)
//   C = dhosmc_mex('controller_parameters')             the keys of params (struct array)
//   C = dhosmc_mex('controller_parameter_cases')        the table's test cases (struct array)
// Errors: identifiers dhosmc:InputError and dhosmc:NumericalError with the CLI's messages.
// Build: mkoctfile --mex (Octave) or mex (MATLAB), C++20, linking libdhosmc and its dependencies.
#include <mex.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "dhosmc/analysis/controller_design.hpp"
#include "dhosmc/analysis/metrics.hpp"
#include "dhosmc/analysis/run_scenario.hpp"
#include "dhosmc/analysis/sweep.hpp"
#include "dhosmc/control/controller_parameters.hpp"
#include "dhosmc/control/delayed_hosmc.hpp"
#include "dhosmc/control/factory.hpp"
#include "dhosmc/control/output_feedback.hpp"
#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/design/lmi_design.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"
#include "dhosmc/io/design_file.hpp"
#include "dhosmc/io/outputs.hpp"
#include "dhosmc/io/scenario_file.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"
#include "dhosmc/sim/simulator.hpp"

namespace {

using namespace dhosmc;

std::string get_string(const mxArray* a, const char* what) {
  if (!mxIsChar(a)) throw InputError(std::string(what) + " must be a string");
  char* s = mxArrayToString(a);
  std::string out = s ? s : "";
  mxFree(s);
  return out;
}

double get_scalar(const mxArray* a, const char* what) {  // finite, |x| <= 1e150 (docs/limits.md)
  if (!mxIsDouble(a) || mxIsComplex(a) || mxGetNumberOfElements(a) != 1)
    throw InputError(std::string(what) + " must be a real scalar");
  return checked_number(mxGetScalar(a), what);
}

// The order n: an integer in 1..kMaxOrder, checked before the cast (casting a double beyond the
// range of int is undefined).
int get_order(const mxArray* a) {
  const double v = get_scalar(a, "n");
  if (!(v >= 1 && v <= kMaxOrder) || v != std::floor(v))
    throw InputError("n must be " + integer_range(1, kMaxOrder) + ", got " + std::to_string(v));
  return static_cast<int>(v);
}

Matrix get_matrix(const mxArray* a, const char* what) {
  if (!mxIsDouble(a) || mxIsComplex(a) || mxIsSparse(a))
    throw InputError(std::string(what) + " must be a real double matrix");
  const auto rows = static_cast<Eigen::Index>(mxGetM(a));
  const auto cols = static_cast<Eigen::Index>(mxGetN(a));
  return Eigen::Map<const Matrix>(mxGetPr(a), rows, cols);  // both column-major
}

mxArray* scalar(double v) {
  return mxCreateDoubleScalar(v);
}

mxArray* matrix(const Matrix& m) {
  mxArray* a = mxCreateDoubleMatrix(m.rows(), m.cols(), mxREAL);
  Eigen::Map<Matrix>(mxGetPr(a), m.rows(), m.cols()) = m;
  return a;
}

mxArray* row(const Vector& v) {
  return matrix(v.transpose());
}

mxArray* column(const std::vector<double>& v) {
  mxArray* a = mxCreateDoubleMatrix(v.size(), 1, mxREAL);
  if (!v.empty()) std::memcpy(mxGetPr(a), v.data(), v.size() * sizeof(double));
  return a;
}

/// A 1×1 struct from (name, value) pairs.
mxArray* make_struct(const std::vector<std::pair<std::string, mxArray*>>& fields) {
  mxArray* s = mxCreateStructMatrix(1, 1, 0, nullptr);
  for (const auto& [name, value] : fields)
    mxSetFieldByNumber(s, 0, mxAddField(s, name.c_str()), value);
  return s;
}

mxArray* design_struct(const Design& d) {
  std::vector<std::pair<std::string, mxArray*>> f{{"kind", mxCreateString(d.kind.c_str())},
                                                  {"n", scalar(d.n)},
                                                  {"K", row(d.K)},
                                                  {"P", matrix(d.P)}};
  if (d.X) f.emplace_back("X", matrix(*d.X));
  if (d.Y) f.emplace_back("Y", row(*d.Y));
  if (d.T) f.emplace_back("T", matrix(*d.T));
  if (d.certificate) f.emplace_back("certificate", mxCreateString(d.certificate->c_str()));
  if (d.rho) f.emplace_back("rho", scalar(*d.rho));
  if (d.rho1) f.emplace_back("rho1", scalar(*d.rho1));
  if (d.rho2) f.emplace_back("rho2", scalar(*d.rho2));
  if (d.Delta) f.emplace_back("Delta", scalar(*d.Delta));
  if (d.objective) f.emplace_back("objective", mxCreateString(d.objective->c_str()));
  if (!d.margins.empty()) {
    std::vector<std::pair<std::string, mxArray*>> m;
    for (const auto& [k, v] : d.margins) {
      std::string name = k;
      for (char& c : name)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
      m.emplace_back(name, scalar(v));
    }
    f.emplace_back("margins", make_struct(m));
  }
  return make_struct(f);
}

void norm(int nrhs, const mxArray* prhs[], mxArray* plhs[]) {
  if (nrhs != 3) throw InputError("usage: V = dhosmc_norm(P, Y)");
  const HomogeneousNorm V(get_matrix(prhs[1], "P"));
  const Matrix Y = get_matrix(prhs[2], "Y");
  const int n = V.order();
  if (Y.size() == n && (Y.rows() == 1 || Y.cols() == 1)) {
    plhs[0] = scalar(V(Eigen::Map<const Vector>(Y.data(), n)));
    return;
  }
  if (Y.cols() != n)
    throw InputError("Y must be an n-vector or m x n (one point per row), n = " +
                     std::to_string(n));
  std::vector<double> out(Y.rows());
  const Matrix rows = Y.transpose();  // one point per column: contiguous
  V.evaluate_rows(rows.data(), out.size(), out.data());
  plhs[0] = column(out);
}

/// N×n column-major from the row-major samples.
mxArray* samples(const std::vector<double>& flat, int n) {
  const std::size_t rows = flat.size() / n;
  mxArray* a = mxCreateDoubleMatrix(rows, n, mxREAL);
  double* p = mxGetPr(a);
  for (std::size_t r = 0; r < rows; ++r)
    for (int c = 0; c < n; ++c) p[c * rows + r] = flat[r * n + c];
  return a;
}

std::string simulate(int nrhs, const mxArray* prhs[], mxArray* plhs[]) {
  if (nrhs < 2 || nrhs > 3) throw InputError("usage: R = dhosmc_simulate(file[, overrides])");
  const std::string path = get_string(prhs[1], "file");
  std::vector<std::string> sets;
  if (nrhs == 3) {
    if (mxIsChar(prhs[2])) {
      sets.push_back(get_string(prhs[2], "overrides"));
    } else if (mxIsCell(prhs[2])) {
      for (std::size_t i = 0; i < mxGetNumberOfElements(prhs[2]); ++i)
        sets.push_back(get_string(mxGetCell(prhs[2], i), "overrides{i}"));
    } else {
      throw InputError("overrides must be a cell array of 'key=value' strings");
    }
  }
  const ScenarioFile f = read_scenario_file(path, sets, ScenarioChecks::kData);
  const Scenario& s = f.scenario;
  ScenarioRun run(s, metrics_options(f));  // validates, building every run object once
  TraceRecorder recorder(s, f.output.every);
  const RunResult r = run.run(recorder);  // InputError if δ_n ≠ 0 at some time
  const int n = s.order;
  // x_ref only with a [reference]: the struct of a regulation scenario stays as it was.
  const bool reference = !s.reference.r.empty();
  const char* names[] = {"name", "kind", "t",   "x",    "y",       "u",
                         "d",    "V",    "Psi", "xhat", "metrics", "x_ref"};
  mxArray* ctrl = mxCreateStructMatrix(1, s.controllers.size(), reference ? 12 : 11, names);
  const auto metric_name = metric_names(n);
  for (std::size_t i = 0; i < s.controllers.size(); ++i) {
    const Trace& l = recorder.traces()[i];
    mxSetField(ctrl, i, "name", mxCreateString(s.controllers[i].name.c_str()));
    mxSetField(ctrl, i, "kind", mxCreateString(kind_name(s.controllers[i]).c_str()));
    mxSetField(ctrl, i, "t", column(l.t));
    mxSetField(ctrl, i, "x", samples(l.x, n));
    mxSetField(ctrl, i, "y", samples(l.y, n));
    mxSetField(ctrl, i, "u", column(l.u));
    mxSetField(ctrl, i, "d", column(l.d));
    mxSetField(ctrl, i, "V", column(l.V));
    mxSetField(ctrl, i, "Psi", column(l.psi));
    // x̂ of the controller's observer; [] for a controller without one.
    mxSetField(ctrl, i, "xhat",
               l.has_observer ? samples(l.xhat, n) : mxCreateDoubleMatrix(0, 0, mxREAL));
    if (reference) mxSetField(ctrl, i, "x_ref", samples(l.x_ref, n));
    const RunMetrics& m = r.metrics[i];
    const auto values = metric_values(m);
    std::vector<std::pair<std::string, mxArray*>> mf;
    for (std::size_t k = 0; k < metric_name.size(); ++k)
      mf.emplace_back(metric_name[k], scalar(values[k]));
    mf.emplace_back("samples", scalar(static_cast<double>(m.samples)));
    mf.emplace_back("diverged", mxCreateLogicalScalar(r.status[i].diverged));
    if (r.status[i].diverged) {
      mf.emplace_back("diverged_at", scalar(r.status[i].time));
      mf.emplace_back("reason", mxCreateString(r.status[i].reason.c_str()));
    }
    mxSetField(ctrl, i, "metrics", make_struct(mf));
  }
  plhs[0] = make_struct({{"order", scalar(n)},
                         {"seed", scalar(static_cast<double>(s.simulation.seed))},
                         {"step", scalar(s.simulation.step)},
                         {"duration", scalar(s.simulation.duration)},
                         {"every", scalar(recorder.every())},
                         {"table", mxCreateString(metrics_table(s, r.metrics, r.status).c_str())},
                         {"controllers", ctrl}});
  return r.divergence;
}

// ---- controllers from the table of dhosmc/control/controller_parameters.hpp -------------------

// An Octave value as the table's type wants it (an integer is an integral double), else the
// words of the other front-ends: "chi must be a number, got char". Ranges are set_parameter's.
ParameterValue octave_value(const mxArray* a, const ControllerParameter& p) {
  auto wrong = [&] {
    return InputError(p.key + " must be " + std::string(expected_text(p.type)) + ", got " +
                      mxGetClassName(a));
  };
  const bool real = mxIsDouble(a) && !mxIsComplex(a) && !mxIsSparse(a);
  const bool one = mxGetNumberOfElements(a) == 1;
  switch (p.type) {
    case ParameterType::kNumber:
      if (!real || !one) throw wrong();
      return mxGetScalar(a);
    case ParameterType::kInteger: {
      if (!real || !one) throw wrong();
      const double v = mxGetScalar(a);
      if (v != std::floor(v)) throw wrong();
      if (!(std::fabs(v) < 9e18)) {  // beyond int64 (or inf): out of range, before the cast
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.17g", v);
        throw InputError(p.key + " must be " + integer_range(p.lo, p.hi) + ", got " + buf);
      }
      return static_cast<std::int64_t>(v);
    }
    case ParameterType::kVector:
      if (!real || (mxGetM(a) > 1 && mxGetN(a) > 1)) throw wrong();
      return Vector(Eigen::Map<const Vector>(mxGetPr(a), mxGetNumberOfElements(a)));
    case ParameterType::kMatrix:
      if (!real) throw wrong();
      return get_matrix(a, p.key.c_str());
    case ParameterType::kChoice:
    case ParameterType::kString:
    case ParameterType::kDesign:
      if (!mxIsChar(a)) throw wrong();
      return get_string(a, p.key.c_str());
  }
  throw wrong();
}

mxArray* octave_array(const ParameterValue& v) {
  switch (v.index()) {
    case 0:
      return scalar(std::get<double>(v));
    case 1:
      return scalar(static_cast<double>(std::get<std::int64_t>(v)));
    case 2:
      return mxCreateString(std::get<std::string>(v).c_str());
    case 3:
      return row(std::get<Vector>(v));
    default:
      return matrix(std::get<Matrix>(v));
  }
}

// params.<key> = value, observer.* keys in the sub-struct params.observer.
mxArray* params_struct(const std::vector<std::pair<std::string, ParameterValue>>& params) {
  mxArray* s = mxCreateStructMatrix(1, 1, 0, nullptr);
  mxArray* observer = nullptr;
  for (const auto& [key, value] : params) {
    if (key.rfind("observer.", 0) == 0) {
      if (observer == nullptr) {
        observer = mxCreateStructMatrix(1, 1, 0, nullptr);
        mxSetFieldByNumber(s, 0, mxAddField(s, "observer"), observer);
      }
      mxSetFieldByNumber(observer, 0, mxAddField(observer, key.c_str() + 9), octave_array(value));
    } else {
      mxSetFieldByNumber(s, 0, mxAddField(s, key.c_str()), octave_array(value));
    }
  }
  return s;
}

// A struct of dhosmc_design_* as a Design, validated like a design file (through its JSON form,
// io/design_file.hpp), as Python's dicts are; the controller then takes it through use_design.
Design design_from_struct(const mxArray* s, int n) {
  for (const char* key : {"kind", "n", "K", "P"})
    if (mxGetField(s, 0, key) == nullptr)
      throw InputError(std::string("design must have the field ") + key +
                       " (a struct of dhosmc_design_homogeneous or dhosmc_design_lmi)");
  auto matrix_field = [&](const char* key) {
    return get_matrix(mxGetField(s, 0, key), ("design." + std::string(key)).c_str());
  };
  auto vector_field = [&](const char* key) {
    const Matrix m = matrix_field(key);
    if (m.rows() > 1 && m.cols() > 1)
      throw InputError("design." + std::string(key) + " must be a vector");
    return Vector(Eigen::Map<const Vector>(m.data(), m.size()));
  };
  auto number_field = [&](const char* key) -> std::optional<double> {
    const mxArray* v = mxGetField(s, 0, key);
    if (v == nullptr) return std::nullopt;
    return get_scalar(v, ("design." + std::string(key)).c_str());
  };
  auto string_field = [&](const char* key) -> std::optional<std::string> {
    const mxArray* v = mxGetField(s, 0, key);
    if (v == nullptr) return std::nullopt;
    return get_string(v, ("design." + std::string(key)).c_str());
  };
  Design d;
  d.kind = *string_field("kind");
  const double order = *number_field("n");
  if (!(order >= 1 && order <= kMaxOrder) || order != std::floor(order))
    throw InputError("design.n must be " + integer_range(1, kMaxOrder) + ", got " +
                     shortest_number(order));
  d.n = static_cast<int>(order);
  d.K = vector_field("K");
  d.P = matrix_field("P");
  if (mxGetField(s, 0, "X") != nullptr) d.X = matrix_field("X");
  if (mxGetField(s, 0, "Y") != nullptr) d.Y = vector_field("Y");
  if (mxGetField(s, 0, "T") != nullptr) d.T = matrix_field("T");
  d.rho = number_field("rho");
  d.rho1 = number_field("rho1");
  d.rho2 = number_field("rho2");
  d.Delta = number_field("Delta");
  d.objective = string_field("objective");
  d.certificate = string_field("certificate");
  return design_from_json_string(design_to_json_string(d), "struct", n > 0 ? n : -1);
}

/// A controller built from the table, with what it was built from (the values given).
struct BuiltController {
  std::unique_ptr<Controller> controller;
  ControllerSpec spec;
  double step = 0.0;
};

// The params struct: the keys of controller_parameters() (params.observer a struct of the
// observer.* keys), and step (the sampling step; default `default_step`). n > 0: the plant order
// (params.n refused); n = 0: params.n if given, else what the parameters imply.
BuiltController octave_controller(const std::string& kind, const mxArray* params,
                                  double default_step, int n) {
  ControllerBuilder b(kind);
  double step = default_step;
  b.set("step", step);
  if (n > 0) b.set("n", std::int64_t{n});
  std::vector<std::pair<std::string, const mxArray*>> items;
  if (!mxIsEmpty(params)) {
    if (!mxIsStruct(params) || mxGetNumberOfElements(params) != 1)
      throw InputError("params must be a struct (its fields: controller_parameters)");
    for (int i = 0; i < mxGetNumberOfFields(params); ++i) {
      const std::string name = mxGetFieldNameByNumber(params, i);
      const mxArray* v = mxGetFieldByNumber(params, 0, i);
      if (name != "observer") {
        items.emplace_back(name, v);
        continue;
      }
      if (!mxIsStruct(v) || mxGetNumberOfElements(v) != 1)
        throw InputError(std::string("observer must be a struct (kind = 'levant', order, L, "
                                     "...), got ") +
                         mxGetClassName(v));
      for (int j = 0; j < mxGetNumberOfFields(v); ++j)
        items.emplace_back("observer." + std::string(mxGetFieldNameByNumber(v, j)),
                           mxGetFieldByNumber(v, 0, j));
    }
  }
  for (const auto& [name, value] : items) {
    if (name != "n") continue;
    if (n > 0) throw InputError("n is not a parameter here: the plant order is Y's columns");
    b.set("n", octave_value(value, b.parameter("n")));
    n = b.order();  // the order a design must have, whichever field comes first
  }
  for (const auto& [name, value] : items) {
    if (name == "n") continue;
    const ControllerParameter& p = b.parameter(name);
    if (name == "step") {
      step = get_scalar(value, "step");
      b.set("step", step);
    } else if (p.type == ParameterType::kDesign) {  // a struct of dhosmc_design_* or a file
      if (mxIsStruct(value) && mxGetNumberOfElements(value) == 1) {
        use_design(b.spec(), design_from_struct(value, n));
      } else {
        const std::string file = std::get<std::string>(octave_value(value, p));
        use_design(b.spec(), read_design_file(file, n > 0 ? n : -1), file);
      }
      b.given(name);
    } else {
      b.set(name, octave_value(value, p));
    }
  }
  BuiltController out;
  out.controller = b.build();
  out.spec = b.spec();
  out.step = step;
  return out;
}

void control(int nrhs, const mxArray* prhs[], mxArray* plhs[]) {
  if (nrhs != 5) throw InputError("usage: R = dhosmc_control(kind, params, T, Y)");
  const std::string kind = get_string(prhs[1], "kind");
  const Matrix T = get_matrix(prhs[3], "T");
  const Matrix Y = get_matrix(prhs[4], "Y");
  const auto m = T.size();
  if ((T.rows() > 1 && T.cols() > 1) || Y.rows() != m)
    throw InputError("T must be an m-vector and Y m x n (one sample per row), m = " +
                     std::to_string(m) + ", Y has " + std::to_string(Y.rows()) + " rows");
  for (Eigen::Index i = 0; i < T.size(); ++i) checked_number(T.data()[i], "T");
  for (Eigen::Index i = 0; i < Y.size(); ++i) checked_number(Y.data()[i], "Y");
  const int n = static_cast<int>(Y.cols());
  if (n < 1 || n > kMaxOrder)
    throw InputError("Y must have n = 1.." + std::to_string(kMaxOrder) + " columns, got " +
                     std::to_string(n));
  auto c = octave_controller(kind, prhs[2], m >= 2 ? T.data()[1] - T.data()[0] : 0.0, n).controller;
  std::vector<double> u(m), V(m), psi(m);
  Vector y(n);
  for (Eigen::Index i = 0; i < m; ++i) {
    y = Y.row(i).transpose();
    const ControlSample s = c->step(T.data()[i], y);
    u[i] = s.u, V[i] = s.V, psi[i] = s.psi;
  }
  plhs[0] = make_struct({{"u", column(u)}, {"V", column(V)}, {"psi", column(psi)}});
}

// ---- controllers held by the MEX file for dhosmc_controller (a classdef around an id) ---------

// While any controller is held the MEX file is locked (mexLock), so that `clear` cannot unload it
// and leave dhosmc_controller objects with dangling ids.
std::map<std::uint64_t, BuiltController>& held() {
  static std::map<std::uint64_t, BuiltController> controllers;
  return controllers;
}

// The id of a held controller (0: not an id a controller can have).
std::uint64_t controller_id(const mxArray* a) {
  const double id = get_scalar(a, "id");
  return id >= 1 && id < 9e15 && id == std::floor(id) ? static_cast<std::uint64_t>(id) : 0;
}

BuiltController& held_controller(const mxArray* a) {
  const auto it = held().find(controller_id(a));
  if (it == held().end())
    throw InputError("id " + shortest_number(mxGetScalar(a)) +
                     " is not a live dhosmc_controller (deleted?)");
  return it->second;
}

void controller_new(int nrhs, const mxArray* prhs[], mxArray* plhs[]) {
  if (nrhs != 3) throw InputError("usage: c = dhosmc_controller(kind, params)");
  static std::uint64_t next_id = 1;
  BuiltController c = octave_controller(get_string(prhs[1], "kind"), prhs[2], 0.0, 0);
  if (held().empty()) mexLock();
  held().emplace(next_id, std::move(c));
  plhs[0] = scalar(static_cast<double>(next_id++));
}

void controller_delete(const mxArray* id) {
  if (held().erase(controller_id(id)) != 0 && held().empty()) mexUnlock();
}

// The values a controller was built from: what dhosmc_controller exposes as read-only
// properties ([] where the kind has no such parameter).
mxArray* controller_info(const BuiltController& b) {
  const Controller& c = *b.controller;
  const ControllerSpec& s = b.spec;
  const bool ilf = s.kind == ControllerKind::kHosmc || s.kind == ControllerKind::kDelayedHosmc;
  const bool delayed = s.kind == ControllerKind::kDelayedHosmc;
  auto none = [] { return mxCreateDoubleMatrix(0, 0, mxREAL); };
  auto when = [&](bool applies, double v) { return applies ? scalar(v) : none(); };
  const auto* of = dynamic_cast<const OutputFeedback*>(&c);
  const auto* d = dynamic_cast<const DelayedHosmc*>(of != nullptr ? &of->inner() : &c);
  return make_struct(
      {{"kind", mxCreateString(std::string(c.kind()).c_str())},
       {"order", scalar(c.order())},
       {"sampling_step", scalar(b.step)},
       {"observer", mxCreateLogicalScalar(of != nullptr)},
       {"K", s.K.size() > 0 ? row(s.K) : none()},
       {"P", ilf ? matrix(s.P) : none()},
       {"v_min", when(s.kind == ControllerKind::kHosmc, s.v_min)},
       {"v_max", when(s.kind == ControllerKind::kHosmc, s.v_max)},
       {"u_max", when(ilf, s.u_max)},
       {"chi", when(delayed, s.chi)},
       {"eta", when(delayed, s.eta)},
       {"psi_min", when(delayed, s.psi_min)},
       {"on_nonfinite",
        ilf ? mxCreateString(s.on_nonfinite == fixed::OnNonFinite::kHold ? "hold" : "zero")
            : none()},
       {"window_length", d != nullptr ? scalar(static_cast<double>(d->window_length())) : none()}});
}

// [u, V, psi] = step(id, t, y): one sample, checked as dhosmc_control checks T and Y.
void controller_step(int nlhs, int nrhs, const mxArray* prhs[], mxArray* plhs[]) {
  if (nrhs != 4) throw InputError("usage: [u, V, psi, status] = c.step(t, y)");
  const BuiltController& b = held_controller(prhs[1]);
  Controller& c = *b.controller;
  const double t = get_scalar(prhs[2], "t");
  const Matrix y = get_matrix(prhs[3], "y");
  if ((y.rows() > 1 && y.cols() > 1) || y.size() != c.order())
    throw InputError("y must be a vector of n = " + std::to_string(c.order()) + " numbers, got " +
                     std::to_string(y.rows()) + " x " + std::to_string(y.cols()));
  // An ILF law takes a lost measurement (NaN, inf) as the deployed kernel does: u held or 0 by
  // on_nonfinite, status 2. The other laws (and an observer) have no such rule.
  const bool lost_ok =
      dynamic_cast<const OutputFeedback*>(&c) == nullptr &&
      (b.spec.kind == ControllerKind::kHosmc || b.spec.kind == ControllerKind::kDelayedHosmc);
  if (!lost_ok)
    for (Eigen::Index i = 0; i < y.size(); ++i) checked_number(y.data()[i], "y");
  const ControlSample r = c.step(t, Eigen::Map<const Vector>(y.data(), y.size()));
  plhs[0] = scalar(r.u);
  if (nlhs > 1) plhs[1] = scalar(r.V);
  if (nlhs > 2) plhs[2] = scalar(r.psi);
  if (nlhs > 3) plhs[3] = scalar(r.status);  // kernel.h's bits: 1 time rejected, 2 lost y, 8 gap
}

mxArray* parameters_struct() {
  static const char* const types[] = {"number", "integer", "vector", "matrix",
                                      "choice", "string",  "design"};
  const char* fields[] = {"key", "type", "range", "choices", "kinds", "doc", "default"};
  const auto& table = controller_parameters();
  mxArray* out = mxCreateStructMatrix(1, table.size(), 7, fields);
  auto cell = [](const std::vector<std::string>& v) {
    mxArray* c = mxCreateCellMatrix(1, v.size());
    for (std::size_t i = 0; i < v.size(); ++i) mxSetCell(c, i, mxCreateString(v[i].c_str()));
    return c;
  };
  for (std::size_t i = 0; i < table.size(); ++i) {
    const ControllerParameter& p = table[i];
    std::string range;
    if (p.type == ParameterType::kInteger) range = integer_range(p.lo, p.hi);
    if (p.type == ParameterType::kNumber || p.type == ParameterType::kVector ||
        p.type == ParameterType::kMatrix)
      range = describe(p.range);
    std::vector<std::string> kinds;
    for (const ControllerKind k : p.kinds) kinds.emplace_back(to_string(k));
    mxSetField(out, i, "key", mxCreateString(p.key.c_str()));
    mxSetField(out, i, "type", mxCreateString(types[static_cast<int>(p.type)]));
    mxSetField(out, i, "range", mxCreateString(range.c_str()));
    mxSetField(out, i, "choices", cell(p.choices));
    mxSetField(out, i, "kinds", cell(kinds));
    mxSetField(out, i, "doc", mxCreateString(p.doc.c_str()));
    mxSetField(out, i, "default", mxCreateString(p.default_text.c_str()));
  }
  return out;
}

mxArray* cases_struct() {
  const auto cases = controller_parameter_cases();
  const char* fields[] = {"name", "kind", "params", "error", "n", "step"};
  mxArray* out = mxCreateStructMatrix(1, cases.size(), 6, fields);
  for (std::size_t i = 0; i < cases.size(); ++i) {
    mxSetField(out, i, "name", mxCreateString(cases[i].name.c_str()));
    mxSetField(out, i, "kind", mxCreateString(cases[i].kind.c_str()));
    mxSetField(out, i, "params", params_struct(cases[i].params));
    mxSetField(out, i, "error", mxCreateString(cases[i].error.c_str()));
    mxSetField(out, i, "n", scalar(kCaseOrder));
    mxSetField(out, i, "step", scalar(kCaseStep));
  }
  return out;
}

std::string dispatch(int nlhs, mxArray* plhs[], int nrhs, const mxArray* prhs[]) {
  if (nrhs < 1) throw InputError("usage: dhosmc_mex(command, ...)");
  const std::string cmd = get_string(prhs[0], "command");
  if (cmd == "norm") {
    norm(nrhs, prhs, plhs);
  } else if (cmd == "design_homogeneous") {
    if (nrhs != 3) throw InputError("usage: D = dhosmc_design_homogeneous(n, rho)");
    plhs[0] = design_struct(
        to_design(design_homogeneous(get_order(prhs[1]), get_scalar(prhs[2], "rho"))));
  } else if (cmd == "design_lmi") {
    if (nrhs < 5 || nrhs > 6)
      throw InputError("usage: D = dhosmc_design_lmi(n, rho1, rho2, Delta[, objective])");
    LmiOptions o;
    if (nrhs == 6) o.objective = parse_lmi_objective(get_string(prhs[5], "objective"));
    plhs[0] = design_struct(
        to_design(design_lmi(get_order(prhs[1]), get_scalar(prhs[2], "rho1"),
                             get_scalar(prhs[3], "rho2"), get_scalar(prhs[4], "Delta"), o)));
  } else if (cmd == "simulate") {
    return simulate(nrhs, prhs, plhs);
  } else if (cmd == "control") {
    control(nrhs, prhs, plhs);
  } else if (cmd == "controller_new") {
    controller_new(nrhs, prhs, plhs);
  } else if (cmd == "controller_step") {
    controller_step(nlhs, nrhs, prhs, plhs);
  } else if (cmd == "controller_reset" || cmd == "controller_info") {
    if (nrhs != 2) throw InputError("usage: dhosmc_mex('" + cmd + "', id)");
    BuiltController& c = held_controller(prhs[1]);
    if (cmd == "controller_reset")
      c.controller->reset();
    else
      plhs[0] = controller_info(c);
  } else if (cmd == "controller_delete") {
    if (nrhs != 2) throw InputError("usage: dhosmc_mex('controller_delete', id)");
    controller_delete(prhs[1]);  // an unknown id: nothing to free
  } else if (cmd == "controller_count") {
    plhs[0] = scalar(static_cast<double>(held().size()));
  } else if (cmd == "controller_parameters") {
    plhs[0] = parameters_struct();
  } else if (cmd == "controller_parameter_cases") {
    plhs[0] = cases_struct();
  } else {
    throw InputError("unknown command \"" + cmd +
                     "\" (norm, design_homogeneous, design_lmi, simulate, control, "
                     "controller_new, controller_step, controller_reset, controller_info, "
                     "controller_delete, controller_count, controller_parameters, "
                     "controller_parameter_cases)");
  }
  return "";
}

}  // namespace

void mexFunction(int nlhs, mxArray* plhs[], int nrhs, const mxArray* prhs[]) {
  // mexErrMsgIdAndTxt does not return: call it only after every C++ object is destroyed.
  static char message[4096];
  const char* id = nullptr;
  try {
    const std::string warning = dispatch(nlhs, plhs, nrhs, prhs);
    if (!warning.empty()) {
      std::snprintf(message, sizeof message, "%s", warning.c_str());
      id = "dhosmc:NumericalError";
    }
    if (id) {
      mexWarnMsgIdAndTxt(id, "%s", message);  // the results are returned all the same
      id = nullptr;
    }
  } catch (const InputError& e) {
    std::snprintf(message, sizeof message, "%s", e.what()), id = "dhosmc:InputError";
  } catch (const NumericalError& e) {
    std::snprintf(message, sizeof message, "%s", e.what()), id = "dhosmc:NumericalError";
  } catch (const IoError& e) {
    std::snprintf(message, sizeof message, "%s", e.what()), id = "dhosmc:IoError";
  } catch (const std::exception& e) {
    std::snprintf(message, sizeof message, "internal error: %s", e.what()),
        id = "dhosmc:InternalError";
  }
  if (id) mexErrMsgIdAndTxt(id, "%s", message);
}

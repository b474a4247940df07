// MEX gateway of dhosmc for Octave and MATLAB (plain MEX API): one entry point dispatching on its
// first argument; the dhosmc_*.m functions next to it are the documented interface.
//   V = dhosmc_mex('norm', P, Y)                        Y: n-vector or m×n (one point per row)
//   D = dhosmc_mex('design_homogeneous', n, rho)
//   D = dhosmc_mex('design_lmi', n, rho1, rho2, Delta[, objective])
//   R = dhosmc_mex('simulate', file[, overrides])       overrides: cell array of 'key=value'
//   R = dhosmc_mex('control', kind, params, T, Y)       a fresh controller over samples T, Y
//   C = dhosmc_mex('controller_parameters')             the keys of params (struct array)
//   C = dhosmc_mex('controller_parameter_cases')        the table's test cases (struct array)
// Errors: identifiers dhosmc:InputError and dhosmc:NumericalError with the CLI's messages.
// Build: mkoctfile --mex (Octave) or mex (MATLAB), C++20, linking libdhosmc and its dependencies.
#include <mex.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "dhosmc/analysis/metrics.hpp"
#include "dhosmc/analysis/run_scenario.hpp"
#include "dhosmc/analysis/sweep.hpp"
#include "dhosmc/control/controller_parameters.hpp"
#include "dhosmc/control/factory.hpp"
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
  const char* names[] = {"name", "kind", "t", "x", "y", "u", "d", "V", "Psi", "xhat", "metrics"};
  mxArray* ctrl = mxCreateStructMatrix(1, s.controllers.size(), 11, names);
  const auto metric_name = metric_names(n);
  for (std::size_t i = 0; i < s.controllers.size(); ++i) {
    const Trace& l = recorder.traces()[i];
    mxSetField(ctrl, i, "name", mxCreateString(s.controllers[i].name.c_str()));
    mxSetField(ctrl, i, "kind",
               mxCreateString(std::string(to_string(s.controllers[i].kind)).c_str()));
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

// The params struct: the keys of controller_parameters() (params.observer a struct of the
// observer.* keys), and step (the sampling step; default T(2) − T(1)).
std::unique_ptr<Controller> octave_controller(const std::string& kind, const mxArray* params,
                                              double default_step, int n) {
  ControllerSpec spec;
  spec.kind = controller_kind(kind);
  spec.name = kind;
  double step = default_step;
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
  std::vector<std::string> names{"step", "observer"}, given;
  for (const auto& p : controller_parameters())
    if (p.key != "kind") names.push_back(p.key);
  for (const auto& [name, value] : items) {
    if (name == "step") {
      step = get_scalar(value, "step");
      continue;
    }
    const ControllerParameter* p = find_controller_parameter(name);
    if (p == nullptr || name == "kind") {
      const std::string near = nearest_name(name, names);
      throw InputError("unknown controller parameter \"" + name + "\"" +
                       (near.empty() ? "" : " (did you mean \"" + near + "\"?)"));
    }
    if (const std::string why = not_applicable(spec.kind, name); !why.empty())
      throw InputError(why);
    if (p->type == ParameterType::kDesign) {  // a struct of dhosmc_design_* or a design file
      if (mxIsStruct(value) && mxGetNumberOfElements(value) == 1) {
        const mxArray* K = mxGetField(value, 0, "K");
        const mxArray* P = mxGetField(value, 0, "P");
        if (K == nullptr || P == nullptr) throw InputError("design must have the fields K and P");
        const Matrix k = get_matrix(K, "design.K");
        spec.K = Eigen::Map<const Vector>(k.data(), k.size());
        spec.P = get_matrix(P, "design.P");
      } else {
        const Design d = read_design_file(std::get<std::string>(octave_value(value, *p)), n);
        spec.K = d.K;
        spec.P = d.P;
      }
    } else {
      set_parameter(spec, name, octave_value(value, *p));
    }
    given.push_back(name);
  }
  auto has = [&](const char* k) { return std::find(given.begin(), given.end(), k) != given.end(); };
  if (has("design") && (has("K") || has("P")))
    throw InputError("design and K/P are exclusive: the design supplies K and P");
  if (const std::string m = missing_parameter(spec.kind, given); !m.empty()) throw InputError(m);
  try {
    return make_controller(spec, step, n);
  } catch (const InputError& e) {
    throw InputError(kind + ": " + e.what());
  }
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
  auto c = octave_controller(kind, prhs[2], m >= 2 ? T.data()[1] - T.data()[0] : 0.0, n);
  std::vector<double> u(m), V(m), psi(m);
  Vector y(n);
  for (Eigen::Index i = 0; i < m; ++i) {
    y = Y.row(i).transpose();
    const ControlSample s = c->step(T.data()[i], y);
    u[i] = s.u, V[i] = s.V, psi[i] = s.psi;
  }
  plhs[0] = make_struct({{"u", column(u)}, {"V", column(V)}, {"psi", column(psi)}});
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
  (void)nlhs;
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
  } else if (cmd == "controller_parameters") {
    plhs[0] = parameters_struct();
  } else if (cmd == "controller_parameter_cases") {
    plhs[0] = cases_struct();
  } else {
    throw InputError("unknown command \"" + cmd +
                     "\" (norm, design_homogeneous, design_lmi, simulate, control, "
                     "controller_parameters, controller_parameter_cases)");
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

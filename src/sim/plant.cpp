#include "dhosmc/sim/plant.hpp"

#include <muParser.h>

#include <Eigen/Dense>
#include <cctype>
#include <cmath>
#include <cstdio>

#include "dhosmc/error.hpp"

namespace dhosmc {

std::string_view to_string(PlantKind kind) {
  switch (kind) {
    case PlantKind::kChain:
      return "chain";
    case PlantKind::kLinear:
      return "linear";
    case PlantKind::kNormalForm:
      return "normal-form";
  }
  return "?";
}

namespace {

std::string size_text(const Matrix& m) {
  return std::to_string(m.rows()) + "x" + std::to_string(m.cols());
}

// x1…xn and t bound to vars[0 … n−1] and vars[n].
std::unique_ptr<mu::Parser> make_parser(const std::string& expr, const std::string& key, int n,
                                        double* vars) {
  if (expr.find_first_not_of(" \t") == std::string::npos)
    throw InputError(key + " is empty: write an expression in x1…x" + std::to_string(n) + " and t");
  auto p = std::make_unique<mu::Parser>();
  try {
    p->DefineConst("pi", 3.14159265358979323846);
    p->SetExpr(expr);
    // Names first, so that x4 of a third-order plant gets its own message.
    for (const auto& [name, unused] : p->GetUsedVar()) {
      (void)unused;
      if (name == "t") continue;
      if (name.size() > 1 && name[0] == 'x' &&
          name.find_first_not_of("0123456789", 1) == std::string::npos) {
        const int k = std::atoi(name.c_str() + 1);
        if (k >= 1 && k <= n) continue;
        throw InputError(key + " = \"" + expr + "\" uses " + name + " but the plant has order " +
                         std::to_string(n));
      }
      throw InputError(key + " = \"" + expr + "\": unknown name " + name +
                       " (the variables are x1…x" + std::to_string(n) + " and t)");
    }
    p->ClearVar();
    for (int i = 0; i < n; ++i) p->DefineVar('x' + std::to_string(i + 1), &vars[i]);
    p->DefineVar("t", &vars[n]);
    p->SetExpr(expr);
    p->Eval();
    if (p->GetNumResults() != 1)
      throw InputError(key + " = \"" + expr + "\" has " + std::to_string(p->GetNumResults()) +
                       " comma-separated values: one expression gives one value");
  } catch (const mu::Parser::exception_type& e) {
    throw InputError(key + " = \"" + expr + "\": " + e.GetMsg());
  }
  return p;
}

bool has_expression(const std::string& s) {
  return !s.empty();
}

}  // namespace

void validate(const PlantSpec& s, int n) {
  check_order(n);
  if (s.kind == PlantKind::kChain) {
    if (s.A.size() || s.b.size() || s.c.size())
      throw InputError("plant.A, plant.b and plant.c need plant.kind = \"linear\"");
    if (has_expression(s.f) || has_expression(s.g) || has_expression(s.f_nominal) ||
        has_expression(s.g_nominal))
      throw InputError(
          "plant.f, plant.g, plant.f_nominal and plant.g_nominal need plant.kind = "
          "\"normal-form\"");
    return;
  }
  if (s.kind == PlantKind::kNormalForm) {
    if (s.A.size() || s.b.size() || s.c.size())
      throw InputError("plant.A, plant.b and plant.c need plant.kind = \"linear\"");
    if (!has_expression(s.f))
      throw InputError("plant.f is required for plant.kind = \"normal-form\"");
    if (!has_expression(s.g))
      throw InputError("plant.g is required for plant.kind = \"normal-form\"");
    double vars[kMaxOrder + 1] = {};
    make_parser(s.f, "plant.f", n, vars);
    make_parser(s.g, "plant.g", n, vars);
    if (has_expression(s.f_nominal)) make_parser(s.f_nominal, "plant.f_nominal", n, vars);
    if (has_expression(s.g_nominal)) make_parser(s.g_nominal, "plant.g_nominal", n, vars);
    return;
  }
  // linear
  if (has_expression(s.f) || has_expression(s.g) || has_expression(s.f_nominal) ||
      has_expression(s.g_nominal))
    throw InputError(
        "plant.f, plant.g, plant.f_nominal and plant.g_nominal need plant.kind = \"normal-form\"");
  const std::string want = std::to_string(n);
  if (s.A.rows() != s.A.cols()) throw InputError("plant.A must be square, got " + size_text(s.A));
  if (s.A.rows() != n)
    throw InputError("plant.A is " + size_text(s.A) + ", expected " + want + "x" + want +
                     " (plant.order)");
  if (s.b.size() != n)
    throw InputError("plant.b has " + std::to_string(s.b.size()) + " entries, expected " + want +
                     " (plant.order, the size of plant.A)");
  if (s.c.size() != 0 && s.c.size() != n)
    throw InputError("plant.c has " + std::to_string(s.c.size()) + " entries, expected " + want +
                     " (plant.order)");
  if (!s.A.allFinite()) throw InputError("plant.A has a non-finite entry");
  if (!s.b.allFinite()) throw InputError("plant.b has a non-finite entry");
  if (!s.c.allFinite()) throw InputError("plant.c has a non-finite entry");
  const ChainForm& F = s.form;
  if (F.T.rows() != n || F.T.cols() != n || F.T_inv.rows() != n || F.T_inv.cols() != n ||
      F.a.size() != n)
    throw InputError(
        "plant.A, plant.b: the plant's chain form (T, T_inv, a) is missing or of "
        "the wrong size");
  if (!F.T.allFinite() || !F.T_inv.allFinite() || !F.a.allFinite() || !std::isfinite(F.beta) ||
      F.beta == 0.0)
    throw InputError("plant.A, plant.b: the plant's chain form has a non-finite entry or β = 0");
  // The form is plain data (from the design layer, or a front-end): check that it is the
  // transformation of (A, b), eq. (LS) with ż_n = aᵀz + β u.
  Matrix target = shift_matrix(n);
  target.row(n - 1) = F.a.transpose();
  const Vector en = input_vector(n);
  const double res = (F.T * s.A - target * F.T).norm() + (F.T * s.b - F.beta * en).norm();
  const double scale =
      F.T.norm() * (s.A.norm() + s.b.norm()) + std::abs(F.beta) + F.a.norm() * F.T.norm();
  const double inv_res = (F.T_inv * F.T - Matrix::Identity(n, n)).norm();
  if (!(res <= kChainFormTolerance * scale) || !(inv_res <= 1e-8)) {
    char msg[200];
    std::snprintf(msg, sizeof msg,
                  "plant.A, plant.b: the chain form does not transform the plant (relative "
                  "residual %.3g, |T_inv T - I| = %.3g, limits %.0e and 1e-08)",
                  scale > 0 ? res / scale : res, inv_res, kChainFormTolerance);
    throw InputError(msg);
  }
}

Plant::Plant(const PlantSpec& spec, int n) : kind_(spec.kind), n_(n) {
  validate(spec, n);
  auto sparse_rows = [n](const Matrix& M) {
    std::vector<Sparse> rows(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        if (M(i, j) != 0.0) {
          rows[i].col.push_back(j);
          rows[i].val.push_back(M(i, j));
        }
    return rows;
  };
  if (kind_ == PlantKind::kLinear) {
    A_ = sparse_rows(spec.A);
    T_ = sparse_rows(spec.form.T);
    T_inv_ = sparse_rows(spec.form.T_inv);
    for (int j = 0; j < n; ++j)
      if (spec.form.a[j] != 0.0) {
        a_.col.push_back(j);
        a_.val.push_back(spec.form.a[j]);
      }
    b_ = spec.b;
    beta_ = spec.form.beta;
  } else if (kind_ == PlantKind::kNormalForm) {
    f_ = make_parser(spec.f, "plant.f", n, vars_);
    g_ = make_parser(spec.g, "plant.g", n, vars_);
    f_hat_ =
        make_parser(spec.f_nominal.empty() ? spec.f : spec.f_nominal, "plant.f_nominal", n, vars_);
    g_hat_ =
        make_parser(spec.g_nominal.empty() ? spec.g : spec.g_nominal, "plant.g_nominal", n, vars_);
  }
}

Plant::~Plant() = default;

void Plant::start(const StateVector& x0) {
  if (kind_ != PlantKind::kNormalForm) return;
  const double g = eval(*g_, 0.0, x0);
  if (g == 0.0 || !std::isfinite(g)) {
    char msg[160];
    std::snprintf(msg, sizeof msg, "plant.g is %g at plant.x0 and t = 0: the input must act", g);
    throw InputError(msg);
  }
  g_sign_ = g > 0 ? 1.0 : -1.0;
}

double Plant::eval(mu::Parser& p, double t, const StateVector& x) {
  for (int i = 0; i < n_; ++i) vars_[i] = x[i];
  vars_[n_] = t;
  return p.Eval();
}

bool Plant::rhs(double t, const StateVector& x, double u_plus_d, const StateVector& delta,
                StateVector& xdot) {
  switch (kind_) {
    case PlantKind::kChain:
      for (int i = 0; i + 1 < n_; ++i) xdot[i] = x[i + 1] + delta[i];
      xdot[n_ - 1] = u_plus_d + delta[n_ - 1];
      return true;
    case PlantKind::kLinear:
      // Row by row over the nonzero entries: A x + b (u + d) + δ with A = A_chain and b = e_n
      // gives exactly the chain's x_{i+1} + δ_i and (u + d) + δ_n.
      for (int i = 0; i < n_; ++i) {
        const Sparse& r = A_[i];
        double s = 0.0;
        std::size_t k = 0;
        if (!r.col.empty()) s = r.val[0] * x[r.col[0]], k = 1;
        for (; k < r.col.size(); ++k) s += r.val[k] * x[r.col[k]];
        if (b_[i] != 0.0) s = r.col.empty() ? b_[i] * u_plus_d : s + b_[i] * u_plus_d;
        xdot[i] = s + delta[i];
      }
      return true;
    case PlantKind::kNormalForm: {
      const double f = eval(*f_, t, x);
      const double g = g_->Eval();  // same x, t
      for (int i = 0; i + 1 < n_; ++i) xdot[i] = x[i + 1] + delta[i];
      xdot[n_ - 1] = f + g * u_plus_d + delta[n_ - 1];
      return g * g_sign_ > 0.0 && std::isfinite(g);
    }
  }
  return false;
}

void Plant::to_chain(const StateVector& y, StateVector& z) const {
  if (kind_ != PlantKind::kLinear) {
    z = y;
    return;
  }
  for (int i = 0; i < n_; ++i) {
    const Sparse& r = T_[i];
    double s = 0.0;
    for (std::size_t k = 0; k < r.col.size(); ++k)
      s = k == 0 ? r.val[0] * y[r.col[0]] : s + r.val[k] * y[r.col[k]];
    z[i] = s;
  }
}

void Plant::from_chain(const StateVector& z, StateVector& x) const {
  if (kind_ != PlantKind::kLinear) {
    x = z;
    return;
  }
  for (int i = 0; i < n_; ++i) {
    const Sparse& r = T_inv_[i];
    double s = 0.0;
    for (std::size_t k = 0; k < r.col.size(); ++k)
      s = k == 0 ? r.val[0] * z[r.col[0]] : s + r.val[k] * z[r.col[k]];
    x[i] = s;
  }
}

bool Plant::input(double t, const StateVector& y, const StateVector& z, double v, double& u) {
  switch (kind_) {
    case PlantKind::kChain:
      u = v;
      return std::isfinite(u);
    case PlantKind::kLinear: {
      if (a_.col.empty()) {
        u = beta_ == 1.0 ? v : v / beta_;
      } else {
        double s = a_.val[0] * z[a_.col[0]];
        for (std::size_t k = 1; k < a_.col.size(); ++k) s += a_.val[k] * z[a_.col[k]];
        u = (v - s) / beta_;
      }
      return std::isfinite(u);
    }
    case PlantKind::kNormalForm: {
      const double f_hat = eval(*f_hat_, t, y);
      const double g_hat = g_hat_->Eval();
      if (g_hat == 0.0 || !std::isfinite(g_hat)) return false;
      u = (v - f_hat) / g_hat;
      return std::isfinite(u);
    }
  }
  return false;
}

void Plant::signals_to_chain(double d, const StateVector& delta, double& beta_d,
                             StateVector& delta_z) const {
  beta_d = beta_ * d;
  to_chain(delta, delta_z);
}

double Plant::matched_disturbance(const StateVector& x, const StateVector& z_meas, double u_command,
                                  double u_applied, double d, const StateVector& delta) const {
  if (kind_ != PlantKind::kLinear)  // the chain
    return u_applied == u_command ? d : d + (u_applied - u_command);
  double out = beta_ == 1.0 ? d : beta_ * d;
  if (u_applied != u_command) out += beta_ * (u_applied - u_command);
  if (!a_.col.empty()) {
    // aᵀ(T x − z_meas): the part of −aᵀz the measured z did not cancel.
    double s = 0.0;
    for (std::size_t k = 0; k < a_.col.size(); ++k) {
      const Sparse& r = T_[a_.col[k]];
      double zi = 0.0;
      for (std::size_t m = 0; m < r.col.size(); ++m) zi += r.val[m] * x[r.col[m]];
      s += a_.val[k] * (zi - z_meas[a_.col[k]]);
    }
    out += s;
  }
  const Sparse& last = T_[n_ - 1];
  double td = 0.0;
  for (std::size_t m = 0; m < last.col.size(); ++m) td += last.val[m] * delta[last.col[m]];
  if (td != 0.0) out += td;
  return out;
}

}  // namespace dhosmc

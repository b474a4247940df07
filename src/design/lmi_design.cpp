#include "dhosmc/design/lmi_design.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>

#include "dhosmc/design/sdp.hpp"
#include "dhosmc/error.hpp"

namespace dhosmc {
namespace {

double min_eig(const Matrix& M) {
  Eigen::SelfAdjointEigenSolver<Matrix> es(0.5 * (M + M.transpose()), Eigen::EigenvaluesOnly);
  return es.eigenvalues().minCoeff();
}

double norm_inf(const Matrix& M) {
  return M.cwiseAbs().rowwise().sum().maxCoeff();
}

void check_parameter(double v, const char* name) {
  if (!std::isfinite(v) || !(v > 0))
    throw InputError(std::string(name) + " must be finite and > 0, got " + std::to_string(v));
}

sdp::Expr trace(const sdp::Expr& E) {
  sdp::Expr t = sdp::Expr::zero(1, 1);
  for (int i = 0; i < E.rows(); ++i)
    t = t + Vector::Unit(E.rows(), i).transpose() * E * Vector::Unit(E.rows(), i);
  return t;
}

}  // namespace

const char* to_string(LmiObjective o) {
  switch (o) {
    case LmiObjective::kBalanced:
      return "balanced";
    case LmiObjective::kTrace:
      return "trace";
    case LmiObjective::kGain:
      return "gain";
    case LmiObjective::kFeasibility:
      return "feasibility";
  }
  return "unknown";
}

LmiObjective parse_lmi_objective(const std::string& s) {
  for (LmiObjective o : {LmiObjective::kBalanced, LmiObjective::kTrace, LmiObjective::kGain,
                         LmiObjective::kFeasibility})
    if (s == to_string(o)) return o;
  throw InputError("--objective must be balanced, trace, gain or feasibility, got \"" + s + "\"");
}

std::map<std::string, double> lmi_margins(const Matrix& X, const Vector& Y, double rho1,
                                          double rho2) {
  const int n = static_cast<int>(X.rows());
  const Matrix A = shift_matrix(n), G = dilation_generator(n);
  const Vector b = input_vector(n);
  const Matrix XG = X * G + G * X;
  const Matrix Ups = X * A.transpose() + A * X + Y * b.transpose() + b * Y.transpose() + rho1 * XG;
  Matrix L1(n + 1, n + 1);
  L1 << Ups, b, b.transpose(), Matrix::Constant(1, 1, -rho2);
  Matrix L2(2 * n, 2 * n);
  L2 << XG, X, X, Matrix::Identity(n, n);
  std::map<std::string, double> m;
  m["X"] = min_eig(X);
  m["Upsilon"] = min_eig(-L1);
  m["Schur"] = min_eig(L2);
  m["Upsilon_scale"] = norm_inf(L1);
  m["Schur_scale"] = norm_inf(L2);
  return m;
}

LmiDesign design_lmi(int n, double rho1, double rho2, double Delta, const LmiOptions& options) {
  if (n < 1 || n > kMaxOrder)
    throw InputError("order n = " + std::to_string(n) + " is outside the supported range 1.." +
                     std::to_string(kMaxOrder));
  check_parameter(rho1, "rho1");
  check_parameter(rho2, "rho2");
  check_parameter(Delta, "Delta");
  if (!(rho1 > rho2 * Delta * Delta))
    throw InputError("rho1 must exceed rho2*Delta^2 (Theorem 1): rho1 = " + std::to_string(rho1) +
                     ", rho2*Delta^2 = " + std::to_string(rho2 * Delta * Delta));

  const Matrix A = shift_matrix(n), G = dilation_generator(n);
  const Vector b = input_vector(n);
  const Matrix I = Matrix::Identity(n, n);
  std::string failures;
  for (double c : options.scalings) {
    const Matrix D = dilation(n, c);
    sdp::Problem pb;
    const sdp::Expr Xt = pb.symmetric(n, "X~");
    const sdp::Expr Yt = pb.matrix(1, n, "Y~");
    const sdp::Expr XGt = Xt * G + G * Xt;
    // (LMI_imp_Rn) after the congruence by diag(D⁻¹, ·), see the header.
    const sdp::Expr Ups =
        (1.0 / c) * (Xt * A.transpose() + A * Xt + Yt.transpose() * b.transpose() + b * Yt) +
        rho1 * XGt;
    pb.add_psd(Xt, options.margin, "X > 0");
    pb.add_nsd(sdp::block({{Ups, sdp::Expr(Matrix(b / c))},
                           {sdp::Expr(Matrix(b.transpose() / c)),
                            sdp::Expr(Matrix::Constant(1, 1, -rho2))}}),
               options.upsilon_margin, "[Upsilon b; b' -rho2] < 0");
    pb.add_psd(sdp::block({{XGt, Xt * D}, {D * Xt, sdp::Expr::identity(n)}}), 0.0,
               "[XG+GX X; X I] >= 0");
    sdp::Expr cost = sdp::Expr::zero(1, 1);
    if (options.objective == LmiObjective::kBalanced || options.objective == LmiObjective::kTrace) {
      const sdp::Expr W = pb.symmetric(n, "W");
      pb.add_psd(sdp::block({{W, sdp::Expr::identity(n)}, {sdp::Expr::identity(n), Xt}}), 0.0,
                 "[W I; I X~] >= 0");
      cost = cost + trace(W);
    }
    if (options.objective == LmiObjective::kBalanced || options.objective == LmiObjective::kGain) {
      const sdp::Expr t = pb.scalar("t");
      pb.add_psd(sdp::block({{t, Yt}, {Yt.transpose(), sdp::Expr::identity(n)}}), 0.0,
                 "[t Y~; Y~' I] >= 0");
      cost = cost + t;
    }
    pb.minimize(cost);
    const sdp::Result r = pb.solve();
    if (!r.ok()) {
      failures += " c=" + std::to_string(c) + ": " + r.message + ";";
      continue;
    }
    // Back to the original variables and an independent check there.
    LmiDesign d;
    d.n = n;
    d.rho1 = rho1;
    d.rho2 = rho2;
    d.Delta = Delta;
    d.scaling = c;
    d.objective = options.objective;
    const Matrix Xs = r.value(Xt);
    d.X = D * Xs * D;
    d.X = 0.5 * (d.X + d.X.transpose());
    d.Y = (r.value(Yt) * D).transpose();
    Eigen::LLT<Matrix> llt(Xs);
    if (llt.info() != Eigen::Success) {
      failures += " c=" + std::to_string(c) + ": X not positive definite;";
      continue;
    }
    const Matrix Dinv = dilation(n, 1.0 / c);
    d.P = Dinv * llt.solve(I) * Dinv;  // P = D⁻¹ X̃⁻¹ D⁻¹
    d.P = 0.5 * (d.P + d.P.transpose());
    d.K = d.P * d.Y;  // K = Y X⁻¹ (as a column)
    auto m = lmi_margins(d.X, d.Y, rho1, rho2);
    const double tol = 1e-7;
    const bool ok = m["X"] > 0 && m["Upsilon"] >= -tol * (1 + m["Upsilon_scale"]) &&
                    m["Schur"] >= -tol * (1 + m["Schur_scale"]) && d.P.allFinite();
    double pg = 0;
    try {
      pg = min_eig(d.P * G + G * d.P);
    } catch (...) {
    }
    if (!ok || !(pg > 0)) {
      failures += " c=" + std::to_string(c) + ": original-variable check failed (min eig X " +
                  std::to_string(m["X"]) + ", Upsilon " + std::to_string(m["Upsilon"]) +
                  ", Schur " + std::to_string(m["Schur"]) + ", PG+GP " + std::to_string(pg) + ");";
      continue;
    }
    d.margins = {{"X", m["X"]}, {"Upsilon", m["Upsilon"]}, {"Schur", m["Schur"]}, {"PG+GP", pg}};
    d.solver.status = r.message;
    d.solver.code = r.csdp_code;
    d.solver.time_s = r.time_s;
    return d;
  }
  throw NumericalError("LMI design for n = " + std::to_string(n) + " did not verify:" + failures);
}

Design to_design(const LmiDesign& l) {
  Design d;
  d.kind = "lmi";
  d.n = l.n;
  d.K = l.K;
  d.P = l.P;
  d.X = l.X;
  d.Y = l.Y;
  d.rho1 = l.rho1;
  d.rho2 = l.rho2;
  d.Delta = l.Delta;
  d.objective = std::string(to_string(l.objective));
  d.margins = l.margins;
  d.margins["scaling_c"] = l.scaling;
  d.solver = l.solver;
  return d;
}

}  // namespace dhosmc

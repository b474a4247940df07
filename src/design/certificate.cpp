#include "dhosmc/design/certificate.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "dhosmc/design/lmi_design.hpp"
#include "dhosmc/design/sdp.hpp"
#include "dhosmc/error.hpp"

namespace dhosmc {
namespace {

Eigen::VectorXd eigenvalues(const Matrix& M) {
  return Eigen::SelfAdjointEigenSolver<Matrix>(0.5 * (M + M.transpose()), Eigen::EigenvaluesOnly)
      .eigenvalues();
}

void positive(double v, const char* name) {
  if (!std::isfinite(v) || !(v > 0))
    throw InputError(std::string(name) + " must be finite and > 0, got " + std::to_string(v));
}

}  // namespace

Certificate certify(const Design& d, const CertificateOptions& o) {
  const int n = d.n;
  if (!std::isfinite(o.chi) || !(o.chi > 1))
    throw InputError("chi must be finite and > 1, got " + std::to_string(o.chi));
  Certificate c;
  c.n = n;
  c.chi = o.chi;
  c.Delta = o.Delta ? *o.Delta : (d.Delta ? *d.Delta : 1.0);
  positive(c.Delta, "Delta");
  const Matrix& P = d.P;
  const Matrix A = shift_matrix(n), G = dilation_generator(n);
  const Vector b = input_vector(n);
  const Matrix K = d.K.transpose();  // 1×n
  const Matrix PG = P * G + G * P;
  const Matrix Pcl = A.transpose() * P + P * A + P * b * K + K.transpose() * b.transpose() * P;

  c.P_positive = eigenvalues(P).minCoeff() > 0;
  c.PG_min_eig = eigenvalues(PG).minCoeff();
  c.PG_positive = c.PG_min_eig > 0;
  c.PG_at_least_identity = c.PG_min_eig >= 1.0 - 1e-6;

  // ϱ1, ϱ2.
  if (o.rho1 || o.rho2) {
    if (!(o.rho1 && o.rho2)) throw InputError("give both --rho1 and --rho2, or neither");
    c.rho1 = *o.rho1;
    c.rho2 = *o.rho2;
    c.rho_source = "option";
  } else if (d.rho1 && d.rho2) {
    c.rho1 = *d.rho1;
    c.rho2 = *d.rho2;
    c.rho_source = "design";
  } else if (d.rho) {
    c.rho1 = 0.5 * *d.rho;
    const Matrix mPi = -(Pcl + c.rho1 * PG);
    Eigen::LLT<Matrix> llt(mPi);
    if (llt.info() != Eigen::Success)
      throw NumericalError("homogeneous design: -Pi is not positive definite for rho1 = rho/2");
    const Vector Pb = P * b;
    c.rho2 = 1.25 * Pb.dot(llt.solve(Pb));
    c.rho_source = "homogeneous default (rho1 = rho/2, rho2 = 1.25 b'P(-Pi)^-1 Pb)";
  } else {
    throw InputError("the design has neither rho1/rho2 nor rho: give --rho1 and --rho2");
  }
  positive(c.rho1, "rho1");
  positive(c.rho2, "rho2");
  const double slack = c.rho1 - c.rho2 * c.Delta * c.Delta;
  c.rho_condition = slack > 0;
  if (!c.rho_condition)
    throw InputError("rho1 must exceed rho2*Delta^2: rho1 = " + std::to_string(c.rho1) +
                     ", rho2*Delta^2 = " + std::to_string(c.rho2 * c.Delta * c.Delta));

  // (LMI_imp_Rn) for X = P⁻¹, Y = KX (Theorem 1's hypotheses).
  if (c.P_positive) {
    Eigen::LLT<Matrix> llt(P);
    const Matrix X = llt.solve(Matrix::Identity(n, n));
    const Vector Y = X * d.K;
    auto m = lmi_margins(X, Y, c.rho1, c.rho2);
    c.lmi_X = m["X"];
    c.lmi_Upsilon = m["Upsilon"];
    c.lmi_Schur = m["Schur"];
    c.lmi_imp_Rn = m["X"] > 0 && m["Upsilon"] >= -1e-7 * (1 + m["Upsilon_scale"]) &&
                   m["Schur"] >= -1e-7 * (1 + m["Schur_scale"]);
  }
  c.theorem1 = c.lmi_imp_Rn && c.rho_condition;

  // The SDP: minimize γ1 + γ2 + γ3 subject to 𝒬 ⪯ 0.
  sdp::Problem pb;
  const sdp::Expr g1 = pb.scalar("gamma1"), g2 = pb.scalar("gamma2"), g3 = pb.scalar("gamma3");
  const Matrix I = Matrix::Identity(n, n);
  const Matrix PbK = P * b * K;
  const Matrix Pi = Pcl + c.rho1 * PG;
  using sdp::Expr;
  const Expr Z = Expr::zero(n, n), z1 = Expr::zero(1, n);
  auto times_identity = [n](const Expr& g) {  // γ I_n = Σ e_i γ e_iᵀ
    Expr r = Expr::zero(n, n);
    for (int i = 0; i < n; ++i)
      r = r + Matrix(Vector::Unit(n, i)) * g * Matrix(Vector::Unit(n, i).transpose());
    return r;
  };
  const Expr Q = sdp::block({
      {Expr(Pi), Expr(Matrix(P * b)), Expr(PbK), Expr(PbK), Expr(P)},
      {Expr(Matrix(b.transpose() * P)), Expr(Matrix::Constant(1, 1, -c.rho2)), z1, z1, z1},
      {Expr(Matrix(PbK.transpose())), z1.transpose(), -times_identity(g1), Z, Z},
      {Expr(Matrix(PbK.transpose())), z1.transpose(), Z, -times_identity(g2), Z},
      {Expr(P), z1.transpose(), Z, Z, -times_identity(g3)},
  });
  pb.add_nsd(Q, 0.0, "Q <= 0");
  pb.minimize(g1 + g2 + g3);
  const sdp::Result r = pb.solve();
  c.solver_status = r.message;
  c.solver_time_s = r.time_s;
  c.Q_feasible = r.ok();
  const double inf = std::numeric_limits<double>::infinity();
  if (c.Q_feasible) {
    c.gamma1 = r.value(g1)(0, 0);
    c.gamma2 = r.value(g2)(0, 0);
    c.gamma3 = r.value(g3)(0, 0);
    c.Q_max_eig = eigenvalues(r.value(Q)).maxCoeff();
    c.Q_feasible = c.gamma1 > 0 && c.gamma2 > 0 && c.gamma3 > 0;
  }
  if (c.Q_feasible) {
    // The proof uses PG+GP ⪰ I to pass from (D_r(V/Ψ) − I)² ≤ q(PG+GP) to a scalar bound; with
    // λmin(PG+GP) < 1 the same step holds with q scaled by λmin (it reduces to the paper's if ⪰ I).
    const double q = slack * std::min(1.0, c.PG_min_eig) / (4.0 * c.gamma2);
    c.xi = 1.0 + std::min(std::sqrt(q), std::pow(q, 1.0 / (2.0 * n)));
    // min zᵀ(PG+GP)z over zᵀPz = 1: the smallest generalized eigenvalue of (PG+GP, P).
    Eigen::GeneralizedSelfAdjointEigenSolver<Matrix> ge(PG, P, Eigen::EigenvaluesOnly);
    c.alpha = slack / (4.0 * c.gamma1) * ge.eigenvalues().minCoeff();
    c.kappa_delta = 6.0 * c.gamma3 * eigenvalues(P).maxCoeff() / slack;
    const double lx = std::log(c.xi);
    c.rhoV_factor = std::exp(1.0 - c.chi) * std::pow(c.xi, c.chi + 1.0);
    c.chi_min = lx < 1.0 ? (1.0 + lx) / (1.0 - lx) : inf;
    c.rhoV_contracts = c.rhoV_factor < 1.0;
  } else {
    c.xi = c.alpha = c.kappa_delta = c.rhoV_factor = c.chi_min = inf;
  }
  c.theorem3 = c.Q_feasible && c.rho_condition && c.P_positive && c.PG_positive &&
               c.rhoV_contracts && c.chi > 1;
  return c;
}

std::string certificate_to_json_string(const Certificate& c) {
  auto num = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  nlohmann::json j;
  j["n"] = c.n;
  j["chi"] = c.chi;
  j["rho1"] = c.rho1;
  j["rho2"] = c.rho2;
  j["Delta"] = c.Delta;
  j["rho_source"] = c.rho_source;
  j["Q_feasible"] = c.Q_feasible;
  j["gamma1"] = num(c.gamma1);
  j["gamma2"] = num(c.gamma2);
  j["gamma3"] = num(c.gamma3);
  j["Q_max_eig"] = num(c.Q_max_eig);
  j["xi"] = num(c.xi);
  j["alpha"] = num(c.alpha);
  j["rho_delta"] = {{"kappa", num(c.kappa_delta)},
                    {"formula", "max(sqrt(kappa s^2), (kappa s^2)^(1/(2(n-1))))"}};
  j["rhoV_factor"] = num(c.rhoV_factor);
  j["chi_min"] = num(c.chi_min);
  j["rhoV_contracts"] = c.rhoV_contracts;
  j["hypotheses"] = {
      {"P_positive", c.P_positive},
      {"PG_positive", c.PG_positive},
      {"PG_min_eig", c.PG_min_eig},
      {"PG_at_least_identity", c.PG_at_least_identity},
      {"rho1_gt_rho2_Delta2", c.rho_condition},
      {"LMI_imp_Rn", c.lmi_imp_Rn},
      {"LMI_min_eig", {{"X", c.lmi_X}, {"Upsilon", c.lmi_Upsilon}, {"Schur", c.lmi_Schur}}},
      {"theorem1", c.theorem1},
      {"theorem3", c.theorem3}};
  j["solver"] = {{"status", c.solver_status}, {"time_s", c.solver_time_s}};
  return j.dump(2) + "\n";
}

std::string certificate_summary(const Certificate& c) {
  std::ostringstream s;
  s.precision(6);
  auto yn = [](bool b) { return b ? "yes" : "NO"; };
  s << "Theorem 3 certificate, n = " << c.n << ", chi = " << c.chi << "\n";
  s << "  rho1 = " << c.rho1 << ", rho2 = " << c.rho2 << ", Delta = " << c.Delta << " ("
    << c.rho_source << ")\n";
  s << "  Q <= 0 feasible: " << yn(c.Q_feasible) << " (" << c.solver_status << ")\n";
  if (c.Q_feasible) {
    s << "  gamma1 = " << c.gamma1 << ", gamma2 = " << c.gamma2 << ", gamma3 = " << c.gamma3
      << "  (min gamma1+gamma2+gamma3; lambda_max(Q) = " << c.Q_max_eig << ")\n";
    s << "  xi = " << c.xi << ", alpha = " << c.alpha << ", rho_delta kappa = " << c.kappa_delta
      << "\n";
    s << "  e^(1-chi) xi^(chi+1) = " << c.rhoV_factor << " (< 1: " << yn(c.rhoV_contracts)
      << "); needs chi > " << c.chi_min << "\n";
  }
  s << "  P > 0: " << yn(c.P_positive) << ", PG+GP > 0: " << yn(c.PG_positive) << " (lambda_min "
    << c.PG_min_eig << ", >= I: " << yn(c.PG_at_least_identity) << ")\n";
  s << "  rho1 > rho2 Delta^2: " << yn(c.rho_condition) << "\n";
  s << "  LMI_imp_Rn with X = P^-1, Y = KX: " << yn(c.lmi_imp_Rn) << " (min eig X " << c.lmi_X
    << ", -[Ups b; b' -rho2] " << c.lmi_Upsilon << ", [XG+GX X; X I] " << c.lmi_Schur << ")\n";
  s << "  Theorem 1/2 hypotheses: " << yn(c.theorem1)
    << "; Theorem 3 ISS-LRF conditions of its proof (Q <= 0, rho_V < 1): " << yn(c.theorem3)
    << "\n";
  return s.str();
}

}  // namespace dhosmc

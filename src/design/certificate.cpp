#include "dhosmc/design/certificate.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "dhosmc/design/lmi_design.hpp"
#include "dhosmc/design/sdp.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"

namespace dhosmc {
namespace {

Eigen::VectorXd eigenvalues(const Matrix& M) {
  return Eigen::SelfAdjointEigenSolver<Matrix>(0.5 * (M + M.transpose()), Eigen::EigenvaluesOnly)
      .eigenvalues();
}

void positive(double v, const char* name) {
  checked_number(v, name, NumberRange::positive());
}

}  // namespace

Certificate certify(const Design& d, const CertificateOptions& o) {
  const int n = d.n;
  checked_number(o.chi, "chi", NumberRange::above(1.0));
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

  // (LMI_imp_Rn) for X = P⁻¹, Y = KX (Theorem 1's hypotheses), certified for the K, P of the
  // design in its coordinates T (lmi_design.hpp), else in the power-of-two diagonal scaling.
  {
    const Matrix T = d.T ? *d.T : power_of_two_scaling(P);
    const LmiCertificate m = certify_lmi(d.K, P, T, c.rho1, c.rho2);
    c.lmi_X = m.X;
    c.lmi_Upsilon = m.Upsilon;
    c.lmi_Schur = m.Schur;
    c.lmi_error_bound = m.error_bound;
    c.lmi_coordinates = d.T ? "design T" : "power-of-two diagonal scaling";
    c.lmi_imp_Rn = m.ok;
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
  sdp::Result r;
  try {
    r = pb.solve();
  } catch (const std::invalid_argument& e) {
    // Q's constant part can dwarf the γ terms (P and K near the input bound 1e150: PbK ~ 1e300),
    // so that the γ columns vanish after scaling: a numerical failure of this SDP, reported as
    // Q_feasible = false like CSDP's own, not an internal error.
    r.status = sdp::Status::kNumericalTrouble;
    r.message = std::string("numerical trouble: ") + e.what();
  }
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
    // (cond_C) uses zᵀ(PG+GP)z ≥ |z|² ≥ 1/λmax(P) on zᵀPz = 1, which needs PG+GP ⪰ I; without
    // it, the exact minimum of zᵀ(PG+GP)z there (the generalized eigenvalue above) replaces
    // 1/λmax(P).
    c.kappa_delta = c.PG_at_least_identity ? 6.0 * c.gamma3 * eigenvalues(P).maxCoeff() / slack
                                           : 6.0 * c.gamma3 / (slack * ge.eigenvalues().minCoeff());
    const double lx = std::log(c.xi);
    // e^(1-chi) xi^(chi+1) in logarithms: as a product it is 0 * inf = NaN for chi = 1e300.
    c.rhoV_factor = std::exp((1.0 - c.chi) + (c.chi + 1.0) * lx);
    c.chi_min = lx < 1.0 ? (1.0 + lx) / (1.0 - lx) : inf;
    c.rhoV_contracts = c.rhoV_factor < 1.0;
    // The gains' ξ (top of the header): (cond_B) holds for V/V_y ∈ [1/ξ_g, ξ_g] iff ξ_gⁿ − 1 ≤ √q.
    // The paper writes 4γ1, 4γ2 in α and ξ but 6γ1, 6γ2 in (cond_A), (cond_B): with 1/4 + 1/4 +
    // 1/6 = 2/3 < 1 of ϱ1 − ϱ2Δ² spent, V̇ < 0 still follows (at a smaller rate), and the
    // ultimate bound depends only on where the Razumikhin implication holds, not on the rate.
    c.xi_gain = std::exp(std::log1p(std::sqrt(q)) / n);
    c.rhoV_factor_gain = std::exp((1.0 - c.chi) + (c.chi + 1.0) * std::log(c.xi_gain));
    if (c.P_positive) {
      c.r_xi = level_set_distance(P, c.xi_gain);
      c.lambda_max_X = 1.0 / eigenvalues(P).minCoeff();
      c.X = Eigen::LLT<Matrix>(P).solve(Matrix::Identity(n, n));
    } else {
      c.r_xi = c.lambda_max_X = inf;
    }
  } else {
    c.xi = c.alpha = c.kappa_delta = c.rhoV_factor = c.chi_min = inf;
    c.xi_gain = c.rhoV_factor_gain = c.r_xi = c.lambda_max_X = inf;
  }
  c.theorem3 = c.Q_feasible && c.rho_condition && c.P_positive && c.PG_positive &&
               c.rhoV_contracts && c.chi > 1;
  c.gains = c.Q_feasible && c.rho_condition && c.P_positive && c.PG_positive &&
            c.rhoV_factor_gain < 1.0 && c.r_xi > 0 && c.alpha > 0;
  return c;
}

double level_set_distance(const Matrix& P, double xi) {
  if (!std::isfinite(xi) || !(xi > 1))
    throw InputError("level_set_distance: xi must be finite and > 1, got " + std::to_string(xi));
  const int n = static_cast<int>(P.rows());
  Eigen::LLT<Matrix> llt(0.5 * (P + P.transpose()));
  if (P.cols() != n || n < 1 || llt.info() != Eigen::Success)
    throw InputError("level_set_distance: P must be square and positive definite");
  const Matrix X = llt.solve(Matrix::Identity(n, n));
  // Outer gap h_ξ − h_1 = uᵀE_o u / (√(uᵀB_o u) + √(uᵀXu)), B_o = D(ξ)XD(ξ) = X + E_o; inner
  // gap h_1 − h_{1/ξ} = uᵀE_i u / (√(uᵀXu) + √(uᵀB_i u)), B_i = D(1/ξ)XD(1/ξ) = X − E_i; the
  // entries of E_o, E_i by expm1 (no cancellation for ξ near 1). r_i = n − i (0-based i).
  const double lx = std::log(xi);
  Matrix Eo(n, n), Ei(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double k = 2.0 * n - i - j;
      Eo(i, j) = X(i, j) * std::expm1(k * lx);
      Ei(i, j) = -X(i, j) * std::expm1(-k * lx);
    }
  struct Gap {
    Matrix E, Big, Small;
  };
  const Gap gaps[2] = {{Eo, X + Eo, X}, {Ei, X, X - Ei}};
  auto value = [](const Gap& g, const Vector& u) {
    const double e = u.dot(g.E * u), b = std::sqrt(std::max(0.0, u.dot(g.Big * u))),
                 s = std::sqrt(std::max(0.0, u.dot(g.Small * u)));
    return e / (b + s);
  };
  auto gradient = [](const Gap& g, const Vector& u) {
    const Vector Eu = g.E * u, Bu = g.Big * u, Su = g.Small * u;
    const double e = u.dot(Eu), b = std::sqrt(u.dot(Bu)), s = std::sqrt(u.dot(Su)), d = b + s;
    Vector gr = (2.0 * Eu * d - e * (Bu / b + Su / s)) / (d * d);
    return Vector(gr - u.dot(gr) * u);  // tangent to the sphere
  };
  std::mt19937_64 rng(20240521);
  std::normal_distribution<double> normal;
  const int samples = 2048 * n, keep = 12;
  double best = std::numeric_limits<double>::infinity();
  for (const Gap& g : gaps) {
    std::vector<std::pair<double, Vector>> starts;
    auto consider = [&](Vector u) {
      u.normalize();
      starts.emplace_back(value(g, u), std::move(u));
    };
    for (int i = 0; i < n; ++i) consider(Vector::Unit(n, i));
    for (int k = 0; k < samples; ++k) {
      Vector u(n);
      for (int i = 0; i < n; ++i) u[i] = normal(rng);
      consider(u);
    }
    const auto mid = starts.begin() + std::min<std::ptrdiff_t>(keep, starts.size());
    std::partial_sort(starts.begin(), mid, starts.end(),
                      [](const auto& a, const auto& b) { return a.first < b.first; });
    for (auto it = starts.begin(); it != mid; ++it) {
      Vector u = it->second;
      double f = it->first, step = 1.0;
      for (int iter = 0; iter < 2000 && step > 1e-300; ++iter) {
        const Vector gr = gradient(g, u);
        const double gn = gr.squaredNorm();
        if (!(gn > 0)) break;
        // Armijo backtracking along the geodesic-ish step u − τ g, renormalized.
        bool moved = false;
        for (int bt = 0; bt < 60; ++bt) {
          Vector v = u - step / std::sqrt(gn) * gr;
          v.normalize();
          const double fv = value(g, v);
          if (fv <= f - 1e-4 * step * std::sqrt(gn)) {
            const bool tiny = f - fv <= 1e-15 * std::abs(f);
            u = v, f = fv, moved = true, step *= 2.0;
            if (tiny) step = 0;
            break;
          }
          step *= 0.5;
        }
        if (!moved || step == 0) break;
      }
      best = std::min(best, f);
    }
  }
  return best;
}

double rho_delta(const Certificate& c, double s) {
  if (!c.Q_feasible || !std::isfinite(c.kappa_delta))
    return std::numeric_limits<double>::infinity();
  if (!(s > 0) || c.n < 2) return 0.0;
  const double k = c.kappa_delta * s * s;
  return std::max(std::sqrt(k), std::pow(k, 1.0 / (2.0 * (c.n - 1))));
}

double rho_d(const Certificate& c, double s) {
  if (!c.Q_feasible || !(c.r_xi > 0) || !std::isfinite(c.r_xi) || !(c.alpha > 0))
    return std::numeric_limits<double>::infinity();
  if (!(s > 0)) return 0.0;
  const double inv_n = 1.0 / c.n, a = s / c.r_xi, b = s / std::sqrt(c.alpha);
  // V ≥ s/r and V ≥ (s/r)^{1/n} ⟺ max{V⁻¹, V⁻ⁿ} s ≤ r (the first two lines of eq. rho_d);
  // V/ξ ≥ s/√α and (V/ξ)ⁿ ≥ s/√α ⟺ s ≤ √α min{V/ξ, (V/ξ)ⁿ} (its last line).
  return std::max({a, std::pow(a, inv_n), c.xi_gain * b, c.xi_gain * std::pow(b, inv_n)});
}

UltimateBound certified_ultimate_bound(const Certificate& c, double w_sup, double delta_sup) {
  const double inf = std::numeric_limits<double>::infinity();
  UltimateBound u;
  if (!c.gains) return {inf, inf, inf};
  // Razumikhin (Theorem Teel with ρ_V(s) < s): M(t) = max_{[t−η,t]} V cannot grow above
  // γ = max{ρ_d(‖w‖∞), ρ_δ(‖δ‖∞)} and decreases while above it, M_{k+1} ≤ max{ρ_V(M_k), γ}, so
  // limsup V ≤ γ with no extra factor. ρ_d is taken at ‖w‖∞ (the paper writes |w(t)|): the
  // window's past V_y need V_y ≤ ξ_g max{V, γ} there too, which the sup gives (a point with
  // V < γ lies inside {V ≤ γ}, whose ‖w‖∞-neighbourhood is in {V ≤ ξ_g γ}).
  u.V = std::max(rho_d(c, w_sup), rho_delta(c, delta_sup));
  if (!std::isfinite(u.V)) return {inf, inf, inf};
  u.x_proof = std::sqrt(c.lambda_max_X) * std::max(u.V, std::pow(u.V, c.n));
  if (u.V == 0) return u;
  Matrix DXD = c.X;
  for (int i = 0; i < c.n; ++i)
    for (int j = 0; j < c.n; ++j) DXD(i, j) *= std::pow(u.V, 2.0 * c.n - i - j);
  const double l = eigenvalues(DXD).maxCoeff();
  u.x = std::isfinite(l) ? std::min(std::sqrt(l), u.x_proof) : u.x_proof;
  return u;
}

double decay_rate(const Design& d) {
  const int n = d.n;
  const Matrix& P = d.P;
  const Matrix A = shift_matrix(n), G = dilation_generator(n);
  const Vector b = input_vector(n);
  const Matrix K = d.K.transpose();
  const Matrix PG = P * G + G * P;
  const Matrix Pcl = A.transpose() * P + P * A + P * b * K + K.transpose() * b.transpose() * P;
  if (!(eigenvalues(PG).minCoeff() > 0)) return 0.0;
  Eigen::GeneralizedSelfAdjointEigenSolver<Matrix> ge(
      -0.5 * (Pcl + Pcl.transpose()), 0.5 * (PG + PG.transpose()), Eigen::EigenvaluesOnly);
  return ge.eigenvalues().minCoeff();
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
    s << "  gains: xi_g = (1+sqrt q)^(1/n) = " << c.xi_gain
      << ", e^(1-chi) xi_g^(chi+1) = " << c.rhoV_factor_gain << ", r_xi = " << c.r_xi
      << ", lambda_max(X) = " << c.lambda_max_X << " (certified ultimate bound: " << yn(c.gains)
      << ")\n";
  }
  s << "  P > 0: " << yn(c.P_positive) << ", PG+GP > 0: " << yn(c.PG_positive) << " (lambda_min "
    << c.PG_min_eig << ", >= I: " << yn(c.PG_at_least_identity) << ")\n";
  s << "  rho1 > rho2 Delta^2: " << yn(c.rho_condition) << "\n";
  s << "  LMI_imp_Rn with X = P^-1, Y = KX: " << yn(c.lmi_imp_Rn) << " (certified margins in "
    << c.lmi_coordinates << ": T'PT " << c.lmi_X << ", -[Pi Pb; b'P -rho2] " << c.lmi_Upsilon
    << ", PG+GP-I " << c.lmi_Schur << ")\n";
  s << "  Theorem 1/2 hypotheses: " << yn(c.theorem1)
    << "; Theorem 3 ISS-LRF conditions of its proof (Q <= 0, rho_V < 1): " << yn(c.theorem3)
    << "\n";
  return s.str();
}

}  // namespace dhosmc

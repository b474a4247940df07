#include "dhosmc/design/lmi_design.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <limits>
#include <optional>
#include <string>

#include "../detail/binary128.hpp"
#include "dhosmc/design/plant_transform.hpp"
#include "dhosmc/design/sdp.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"

namespace dhosmc {
namespace {

using Quad = detail::Binary128;

double min_eig(const Matrix& M) {
  Eigen::SelfAdjointEigenSolver<Matrix> es(0.5 * (M + M.transpose()), Eigen::EigenvaluesOnly);
  return es.eigenvalues().minCoeff();
}

double norm_inf(const Matrix& M) {
  return M.cwiseAbs().rowwise().sum().maxCoeff();
}

void check_parameter(double v, const char* name) {  // bounded: rho2 * Delta^2 stays finite
  checked_number(v, name, NumberRange::positive());
}

sdp::Expr trace(const sdp::Expr& E, const Matrix& R) {  // tr(R E) for symmetric R
  sdp::Expr t = sdp::Expr::zero(1, 1);
  for (int i = 0; i < E.rows(); ++i) t = t + Matrix(R.row(i)) * E * Vector::Unit(E.rows(), i);
  return t;
}

std::string num(double v) {
  char s[32];
  std::snprintf(s, sizeof s, "%.3g", v);
  return s;
}

// A symmetric matrix in binary128 with a bound on the absolute error of each entry.
struct QSym {
  int m;
  std::vector<Quad> v;
  Matrix err;  // |computed − exact| ≤ err (entrywise)
  explicit QSym(int m) : m(m), v(static_cast<std::size_t>(m) * m, 0), err(Matrix::Zero(m, m)) {}
  Quad& operator()(int i, int j) { return v[static_cast<std::size_t>(i) * m + j]; }
  Quad operator()(int i, int j) const { return v[static_cast<std::size_t>(i) * m + j]; }
};

constexpr double kUq = 9.63e-35;  // 2⁻¹¹³, unit roundoff of binary128
constexpr double kUd = std::numeric_limits<double>::epsilon() / 2;

// N = SᵀMS with its error bound: the error of M propagated (|S|ᵀ err |S|) plus the rounding of
// the two products of inner dimension m (≤ (2m + 2)u|S|ᵀ|M||S| to first order; the factor 2 covers
// the higher-order terms). Returns the smallest eigenvalue of N (rounded to double) minus a bound
// on every error: that of N, its rounding to double and Eigen's (backward stable, ≤ 10·m·u‖N‖).
double certified_min_eig(const QSym& M, const Matrix& S, double& bound) {
  const int m = M.m;
  std::vector<Quad> MS(static_cast<std::size_t>(m) * m, 0);
  Matrix absM(m, m);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) absM(i, j) = std::abs(static_cast<double>(M(i, j)));
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) {
      Quad s = 0;
      for (int k = 0; k < m; ++k) s += M(i, k) * Quad(S(k, j));
      MS[static_cast<std::size_t>(i) * m + j] = s;
    }
  Matrix N(m, m);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) {
      Quad s = 0;
      for (int k = 0; k < m; ++k) s += Quad(S(k, i)) * MS[static_cast<std::size_t>(k) * m + j];
      N(i, j) = static_cast<double>(s);
    }
  const Matrix absS = S.cwiseAbs();
  const Matrix scale = absS.transpose() * (absM + M.err) * absS;
  const Matrix E = absS.transpose() * M.err * absS + 2.0 * (2 * m + 2) * kUq * scale;
  N = 0.5 * (N + N.transpose());
  const double normN = N.norm();
  bound = 1.01 * (E.norm() + kUd * normN + 10.0 * m * kUd * normN);
  return min_eig(N) - bound;
}

// The product of the factors, accumulated in binary128 and rounded once: P and K are formed
// from factors whose entries span ~30 orders of magnitude, where double products lose the
// digits that the certificate needs.
Matrix quad_product(const std::vector<Matrix>& factors) {
  int rows = static_cast<int>(factors.front().rows());
  std::vector<Quad> acc(factors.front().data(), factors.front().data() + factors.front().size());
  int cols = static_cast<int>(factors.front().cols());
  for (std::size_t f = 1; f < factors.size(); ++f) {
    const Matrix& B = factors[f];
    std::vector<Quad> next(static_cast<std::size_t>(rows) * B.cols(), 0);
    for (int j = 0; j < B.cols(); ++j)
      for (int k = 0; k < cols; ++k) {
        const Quad b = B(k, j);
        if (b == 0) continue;
        for (int i = 0; i < rows; ++i)
          next[static_cast<std::size_t>(j) * rows + i] +=
              acc[static_cast<std::size_t>(k) * rows + i] * b;
      }
    acc.swap(next);
    cols = static_cast<int>(B.cols());
  }
  Matrix R(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i)
      R(i, j) = static_cast<double>(acc[static_cast<std::size_t>(j) * rows + i]);
  return R;
}

// T⁻¹ to about binary128 accuracy: an LU inverse refined by Newton steps W ← W + W(I − TW), the
// residual formed in binary128.
Matrix accurate_inverse(const Matrix& T) {
  const int n = static_cast<int>(T.rows());
  Matrix W = T.partialPivLu().inverse();
  for (int step = 0; step < 2; ++step) {
    // R = I − TW in quad, then W += W R.
    Matrix TW(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        Quad s = (i == j) ? Quad(1) : Quad(0);
        for (int k = 0; k < n; ++k) s -= Quad(T(i, k)) * Quad(W(k, j));
        TW(i, j) = static_cast<double>(s);
      }
    W += W * TW;
  }
  return W;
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

Matrix power_of_two_scaling(const Matrix& P) {
  const int n = static_cast<int>(P.rows());
  Matrix T = Matrix::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    const double d = P(i, i);
    T(i, i) = d > 0 && std::isfinite(d)
                  ? std::ldexp(1.0, -static_cast<int>(std::lround(std::log2(d) / 2)))
                  : 1.0;
  }
  return T;
}

LmiCertificate certify_lmi(const Vector& K, const Matrix& P, const Matrix& T, double rho1,
                           double rho2) {
  const int n = static_cast<int>(P.rows());
  LmiCertificate c;
  if (P.cols() != n || K.size() != n || T.rows() != n || T.cols() != n || !P.allFinite() ||
      !K.allFinite() || !T.allFinite()) {
    c.failure = "K, P, T must be finite and of order n";
    return c;
  }
  const double g0 = 2 * kUq;  // error of a product and a sum of two doubles' products in quad
  // P (exact), PG + GP (entries P_ij(g_i + g_j): exact in binary128), PG + GP − I.
  QSym MX(n), MPG(n), MS(n), MU(n + 1);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const Quad p = P(i, j);
      MX(i, j) = p;
      MPG(i, j) = p * Quad(weight(n, i) + weight(n, j));
      MS(i, j) = MPG(i, j) - (i == j ? Quad(1) : Quad(0));
      if (i == j) MS.err(i, i) = kUq * std::abs(static_cast<double>(MS(i, i)));
    }
  // Π̂ = FᵀP + PF + ϱ1(PG + GP), F = A + bKᵀ: (FᵀP)_ij = P_{i−1,j} + K_i P_{n−1,j}.
  auto FtP = [&](int i, int j) {
    Quad s = Quad(K(i)) * Quad(P(n - 1, j));
    if (i > 0) s += Quad(P(i - 1, j));
    return s;
  };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const Quad pi = FtP(i, j) + FtP(j, i) + Quad(rho1) * MPG(i, j);
      MU(i, j) = -pi;
      const double mag = std::abs(K(i) * P(n - 1, j)) + std::abs(K(j) * P(n - 1, i)) +
                         (i > 0 ? std::abs(P(i - 1, j)) : 0) + (j > 0 ? std::abs(P(j - 1, i)) : 0) +
                         std::abs(rho1 * P(i, j)) * (weight(n, i) + weight(n, j));
      MU.err(i, j) = 6 * g0 * mag;
    }
  for (int i = 0; i < n; ++i) {  // −Pb = −P e_n
    MU(i, n) = MU(n, i) = -Quad(P(i, n - 1));
  }
  MU(n, n) = Quad(rho2);
  Matrix S = Matrix::Zero(n + 1, n + 1);
  S.topLeftCorner(n, n) = T;
  S(n, n) = 1;
  double b1 = 0, b2 = 0, b3 = 0, b4 = 0;
  c.X = certified_min_eig(MX, T, b1);
  c.Schur = certified_min_eig(MS, T, b2);
  c.Upsilon = certified_min_eig(MU, S, b3);
  c.PG = certified_min_eig(MPG, T, b4);
  c.error_bound = std::max({b1, b2, b3, b4});
  const std::pair<const char*, double> all[] = {{"P > 0", c.X},
                                                {"PG+GP-I >= 0", c.Schur},
                                                {"[Pi Pb; b'P -rho2] <= 0", c.Upsilon},
                                                {"PG+GP > 0", c.PG}};
  for (const auto& [name, v] : all)
    if (!(v > 0))
      c.failure += (c.failure.empty() ? "" : ", ") + std::string(name) + " not certified (margin " +
                   num(v) + " after the error bound " + num(c.error_bound) + ")";
  c.ok = c.failure.empty();
  return c;
}

LmiDesign design_lmi(int n, double rho1, double rho2, double Delta, const LmiOptions& options) {
  if (n < 1 || n > kMaxOrder)
    throw InputError("order n = " + std::to_string(n) + " is outside the supported range 1.." +
                     std::to_string(kMaxOrder));
  check_parameter(rho1, "rho1");
  check_parameter(rho2, "rho2");
  check_parameter(Delta, "Delta");
  if (options.control_bound != 0) check_parameter(options.control_bound, "control bound U");
  if (!(rho1 > rho2 * Delta * Delta))
    throw InputError("rho1 must exceed rho2*Delta^2 (Theorem 1): rho1 = " + std::to_string(rho1) +
                     ", rho2*Delta^2 = " + std::to_string(rho2 * Delta * Delta));

  // The budget counts CPU time (this process's and the CSDP children's), not wall time, so that
  // a result does not depend on the load of the machine.
  auto own_cpu = [] {
    timespec ts{};
    ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  };
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = own_cpu();
  double children_cpu = 0;
  auto elapsed = [&] { return own_cpu() - cpu0 + children_cpu; };
  const Matrix A = shift_matrix(n), G = dilation_generator(n);
  const Vector b = input_vector(n);
  const Matrix I = Matrix::Identity(n, n);

  // One solve in the coordinates x = Tz (W ≈ T⁻¹); objective as in LmiObjective.
  struct Solve {
    sdp::Result r;
    Matrix Xt;
    Vector Yt;
    bool usable = false;  // X̃ positive definite (good enough to build the next T from)
  };
  auto solve = [&](const Matrix& T, const Matrix& W, bool rough, double boost) {
    // The first solve only supplies T: its coordinates are ill-conditioned (X̃'s eigenvalues
    // spread over ~10⁶ at n = 9), so it asks for no margins worth the name and no objective.
    const double shrink = rough ? 1e-6 : boost;
    const LmiObjective objective = rough ? LmiObjective::kFeasibility : options.objective;
    const Matrix At = quad_product({W, A, T}), Gt = quad_product({W, G, T});
    const Vector bt = quad_product({W, Matrix(b)});
    sdp::Problem pb;
    const sdp::Expr Xt = pb.symmetric(n, "X~");
    const sdp::Expr Yt = pb.matrix(1, n, "Y~");
    const sdp::Expr XGt = Xt * Gt.transpose() + Gt * Xt;
    const sdp::Expr Ups =
        Xt * At.transpose() + At * Xt + Yt.transpose() * bt.transpose() + bt * Yt + rho1 * XGt;
    pb.add_psd(Xt, shrink * options.margin, "X~ > 0");
    pb.add_nsd(
        sdp::block({{Ups, sdp::Expr(Matrix(bt))},
                    {sdp::Expr(Matrix(bt.transpose())), sdp::Expr(Matrix::Constant(1, 1, -rho2))}}),
        shrink * options.upsilon_margin, "[Upsilon b; b' -rho2] < 0");
    pb.add_psd(sdp::block({{XGt, Xt * T.transpose()}, {T * Xt, sdp::Expr::identity(n)}}),
               shrink * options.schur_margin, "[XG+GX X; X I] > 0");
    // Ỹ X̃⁻¹ Ỹᵀ ≤ U² (Schur complement); not in the rough solve: its solution only supplies T,
    // and an extra constraint there would change T, hence the objective's coordinates, even
    // where the bound is inactive.
    // Posed as [1, Ỹ/U; Ỹᵀ/U, X̃] ⪰ εI (the congruence by diag(1/U, I)): U² next to X̃ ≈ I
    // would be badly scaled for CSDP once U ≫ 1.
    if (options.control_bound > 0 && !rough) {
      const sdp::Expr Ys = (1.0 / options.control_bound) * Yt;
      pb.add_psd(sdp::block({{sdp::Expr(Matrix::Constant(1, 1, 1.0)), Ys}, {Ys.transpose(), Xt}}),
                 shrink * options.margin, "[1 Y~/U; Y~'/U X~] >= 0");
    }
    sdp::Expr cost = sdp::Expr::zero(1, 1);
    if (objective == LmiObjective::kBalanced || objective == LmiObjective::kTrace) {
      const sdp::Expr Wv = pb.symmetric(n, "W");
      pb.add_psd(sdp::block({{Wv, sdp::Expr::identity(n)}, {sdp::Expr::identity(n), Xt}}), 0.0,
                 "[W I; I X~] >= 0");
      cost = cost + trace(Wv, I);
    }
    if (objective == LmiObjective::kBalanced || objective == LmiObjective::kGain) {
      const sdp::Expr t = pb.scalar("t");
      pb.add_psd(sdp::block({{t, Yt}, {Yt.transpose(), sdp::Expr::identity(n)}}), 0.0,
                 "[t Y~; Y~' I] >= 0");
      cost = cost + t;
    }
    pb.minimize(cost);
    sdp::SolverOptions so;
    so.time_limit_s =
        std::max(1e-3, std::min(options.solve_time_limit_s, options.time_limit_s - elapsed()));
    Solve s;
    s.r = pb.solve(so);
    children_cpu += s.r.cpu_time_s;
    if (s.r.y.allFinite() && (s.r.csdp_code >= 0)) {
      s.Xt = s.r.value(Xt);
      s.Xt = 0.5 * (s.Xt + s.Xt.transpose());
      s.Yt = s.r.value(Yt).transpose();
      s.usable = s.Xt.allFinite() && s.Xt.trace() > 0;
    }
    return s;
  };

  std::string failures;
  auto note = [&](const std::string& what) { failures += " " + what + ";"; };
  // Natural scaling: X₁₁ ≤ 2/(ϱ1ⁿ⁻¹n!)² for every X feasible in (LMI_imp_Rn), and
  // X̃ = D_r(c)⁻¹XD_r(c)⁻¹ has X̃₁₁ = c⁻²ⁿX₁₁: c₀ = (ϱ1ⁿ⁻¹n!)^(−1/n) makes its bound 2.
  double log_c0 = (n - 1) * std::log(rho1);
  for (int k = 2; k <= n; ++k) log_c0 += std::log(static_cast<double>(k));
  const double c0 = std::exp(-log_c0 / n);
  for (double factor : options.scalings) {
    if (!std::isfinite(factor) || !(factor > 0))
      throw InputError("LMI scalings must be finite and > 0");
    const double c = c0 * factor;
    if (elapsed() >= options.time_limit_s) break;
    Matrix T = dilation(n, c), W = dilation(n, 1.0 / c);
    const std::string at = "c=" + num(c);
    std::optional<LmiDesign> best;
    // Margins are raised after a certificate fails: the rounding of K and P to double can eat
    // more than the solver's margin (notably at n = 12, ϱ1 = 2).
    double boost = 1;
    for (int round = 0; round <= options.rounds; ++round) {
      if (elapsed() >= options.time_limit_s) break;
      const Solve s = solve(T, W, round == 0, boost);
      const std::string where = at + " round " + std::to_string(round);
      if (!s.usable) {
        note(where + ": " + s.r.message);
        break;
      }
      Eigen::SelfAdjointEigenSolver<Matrix> es(s.Xt);
      const double lmax = es.eigenvalues().maxCoeff(), lmin = es.eigenvalues().minCoeff();
      const double cond = lmin > 0 ? lmax / lmin : std::numeric_limits<double>::infinity();
      if (s.r.ok() && round > 0 && lmin > 0) {
        // K = Ỹ X̃⁻¹ W, P = Wᵀ X̃⁻¹ W: from the factors, never through X = T X̃ Tᵀ.
        const Matrix XtInv = Eigen::LLT<Matrix>(s.Xt).solve(I);
        LmiDesign d;
        d.n = n;
        d.rho1 = rho1;
        d.rho2 = rho2;
        d.Delta = Delta;
        d.scaling = c;
        d.rounds = round;
        d.objective = options.objective;
        // The certificate's coordinates T X̃: there TᵀPT = X̃ and its blocks are the solver's.
        d.T = quad_product({T, s.Xt});
        d.P = quad_product({W.transpose(), XtInv, W});
        d.P = d.P.triangularView<Eigen::Upper>();
        d.P = Matrix(d.P.selfadjointView<Eigen::Upper>());
        d.K = quad_product({Matrix(s.Yt.transpose()), XtInv, W}).transpose();
        d.X = T * s.Xt * T.transpose();
        d.X = 0.5 * (d.X + d.X.transpose());
        d.Y = T * s.Yt;
        const LmiCertificate cert = certify_lmi(d.K, d.P, d.T, rho1, rho2);
        std::string norm_failure;
        if (cert.ok && options.control_bound > 0) {
          const double u = ilf_control_bound(d.P, d.K);
          if (!(u <= options.control_bound * (1 + 1e-8)))
            norm_failure = "its control bound sqrt(K P^-1 K^T) = " + num(u) +
                           " exceeds U = " + num(options.control_bound);
        }
        if (cert.ok && norm_failure.empty()) {
          try {
            HomogeneousNorm check(d.P);  // what the rest of dhosmc demands of P
          } catch (const InputError& e) {
            norm_failure = std::string("the homogeneous norm refuses P: ") + e.what();
          }
        }
        if (cert.ok && norm_failure.empty()) {
          d.margins = {{"X", cert.X},
                       {"Upsilon", cert.Upsilon},
                       {"Schur", cert.Schur},
                       {"PG+GP", cert.PG},
                       {"error_bound", cert.error_bound}};
          d.solver.status = s.r.message;
          d.solver.code = s.r.csdp_code;
          d.solver.time_s =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          // A well-conditioned X̃ ends the rounds; otherwise one more may do better, and this
          // one is kept in case it does not.
          if (cond <= 1e3 || round == options.rounds) return d;
          if (!best) best = d;
        }
        if (!cert.ok) {
          note(where + ": " + cert.failure);
          boost = std::min(4 * boost, 16.0);
        } else if (!norm_failure.empty())
          note(where + ": " + norm_failure);
      } else if (round > 0) {
        note(where + ": " + s.r.message);
      }
      // Next coordinates: X̃ = VΛVᵀ, T ← T V Λ^{1/2} (the rough solve's X̃ may be slightly
      // indefinite: its eigenvalues are clamped, only its eigenvectors and scales matter).
      const Vector l = es.eigenvalues().cwiseMax(1e-14 * lmax).cwiseSqrt();
      T = T * es.eigenvectors() * l.asDiagonal();
      W = accurate_inverse(T);
    }
    if (best) return *best;
  }
  if (elapsed() >= options.time_limit_s)
    note("time limit of " + num(options.time_limit_s) + " s reached");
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
  d.T = l.T;
  d.rho1 = l.rho1;
  d.rho2 = l.rho2;
  d.Delta = l.Delta;
  d.objective = std::string(to_string(l.objective));
  d.margins = l.margins;
  d.margins["scaling_c"] = l.scaling;
  d.margins["rounds"] = l.rounds;
  d.certificate =
      "(LMI_imp_Rn) for X = P^-1, Y = K X, certified for these K, P (doubles) in the coordinates "
      "x = T z: margins X, Schur, Upsilon, PG+GP are the smallest eigenvalues of T'PT, "
      "T'(PG+GP-I)T, -diag(T,1)'[Pi Pb; b'P -rho2]diag(T,1), T'(PG+GP)T (Pi = (A+bK)'P + P(A+bK) "
      "+ rho1(PG+GP)), each minus error_bound, a bound on its rounding errors";
  d.solver = l.solver;
  return d;
}

}  // namespace dhosmc

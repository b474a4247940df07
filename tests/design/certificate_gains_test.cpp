// Theorem 3's asymptotic gains: r_ξ against an independent brute force, ρ_d and ρ_δ (their
// defining implications, limits and homogeneity) and the certified ultimate bound against
// simulations of the delayed HOSMC.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "../test_util.hpp"
#include "dhosmc/control/factory.hpp"
#include "dhosmc/design/certificate.hpp"
#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/design/lmi_design.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/io/design_file.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"
#include "dhosmc/sim/simulator.hpp"

namespace dhosmc {
namespace {

Matrix dilation(int n, double s) {
  Matrix D = Matrix::Zero(n, n);
  for (int i = 0; i < n; ++i) D(i, i) = std::pow(s, n - i);
  return D;
}

// Distance from y to the ellipsoid surface {xᵀPx = 1}, independently of the library: in P's
// eigenbasis the nearest point is x_i = y_i/(1 + tλ_i) with Σ λ_i x_i² = 1 (t > 0 outside,
// t ∈ (−1/λmax, 0) inside), found by bisection; y − x = y tλ/(1 + tλ) has no cancellation.
struct Ellipsoid {
  Eigen::SelfAdjointEigenSolver<Matrix> eig;
  explicit Ellipsoid(const Matrix& P) : eig(P) {}
  double distance(const Vector& y, Vector* nearest = nullptr) const {
    const Vector z = eig.eigenvectors().transpose() * y;
    const Vector& l = eig.eigenvalues();
    auto g = [&](double t) {
      double s = 0;
      for (int i = 0; i < z.size(); ++i) s += l[i] * std::pow(z[i] / (1 + t * l[i]), 2);
      return s - 1;
    };
    double lo, hi;
    if (g(0) > 0) {  // outside: g decreases on [0, ∞)
      lo = 0, hi = 1e-20;
      while (g(hi) > 0) hi *= 2;
    } else {  // inside: g increases on (−1/λmax, 0]
      hi = 0, lo = -1.0 / l.maxCoeff();
    }
    for (int k = 0; k < 200 && lo < hi; ++k) {
      const double m = 0.5 * (lo + hi);
      if (m == lo || m == hi) break;
      (g(m) > 0 ? lo : hi) = m;  // g > 0 left of the root in both cases
    }
    const double t = 0.5 * (lo + hi);
    Vector d(z.size());
    for (int i = 0; i < z.size(); ++i) d[i] = z[i] * t * l[i] / (1 + t * l[i]);
    if (nearest) *nearest = eig.eigenvectors() * (z - d);
    return d.norm();
  }
};

// Brute force: points y on {V = ξ} and {V = 1/ξ} (y = D_r(c)u/√(uᵀPu), u on the unit sphere),
// their distance to {V = 1}, minimized over `samples` directions and then, around each of the 16
// best, over 14 zoomed rounds (radius ÷3 each): for an ill-conditioned P the minimizing
// directions lie in narrow valleys, and the best sample need not be in the right one. An upper
// bound on the true distance (a distance attained).
struct Brute {
  double distance = std::numeric_limits<double>::infinity();
  Vector x, y;  // the attaining pair: V(x) = 1, V(y) ∈ {ξ, 1/ξ}
};
Brute brute_force(const Matrix& P, double xi, int samples) {
  const int n = static_cast<int>(P.rows());
  const Ellipsoid E(P);
  std::mt19937_64 rng(7);
  Brute b;
  for (double c : {xi, 1.0 / xi}) {
    const Matrix D = dilation(n, c);
    auto evaluate = [&](Vector u) {
      u.normalize();
      const Vector y = D * u / std::sqrt(u.dot(P * u));
      Vector x;
      const double d = E.distance(y, &x);
      if (d < b.distance) b.distance = d, b.x = x, b.y = y;
      return std::pair{d, u};
    };
    std::vector<std::pair<double, Vector>> starts;
    for (int k = 0; k < samples; ++k) starts.push_back(evaluate(test::random_direction(n, rng)));
    const auto mid = starts.begin() + std::min<std::ptrdiff_t>(16, starts.size());
    std::partial_sort(starts.begin(), mid, starts.end(),
                      [](const auto& l, const auto& r) { return l.first < r.first; });
    for (auto it = starts.begin(); it != mid; ++it) {
      auto [best, best_u] = *it;
      double radius = 0.05;
      for (int round = 0; round < 14; ++round, radius /= 3) {
        const Vector centre = best_u;
        for (int k = 0; k < samples / 64; ++k) {
          // Two statements: the order of two draws in one expression is unspecified.
          const Vector dir = test::random_direction(n, rng);
          const auto [d, u] =
              evaluate(centre + radius * dir * std::uniform_real_distribution<>(0, 1)(rng));
          if (d < best) best = d, best_u = u;
        }
      }
    }
  }
  return b;
}

struct Case {
  const char* name;
  Matrix P;
  double xi;
};

std::vector<Case> cases() {
  const Design lmi = to_design(design_lmi(3, 1.0, 0.5, 1.0));
  CertificateOptions o;
  const Certificate c = certify(lmi, o);
  return {{"lmi3 at its xi_gain", lmi.P, c.xi_gain},
          {"lmi3, xi = 1.3", lmi.P, 1.3},
          {"homogeneous3 rho 2, xi = 1.01", design_homogeneous(3, 2.0).P, 1.01},
          {"homogeneous2 rho 1, xi = 2", design_homogeneous(2, 1.0).P, 2.0},
          {"lmi2, xi = 1.001", to_design(design_lmi(2, 1.0, 0.5, 1.0)).P, 1.001}};
}

TEST(CertificateGains, LevelSetDistanceMatchesBruteForce) {
  for (const Case& k : cases()) {
    const double r = level_set_distance(k.P, k.xi);
    const Brute b = brute_force(k.P, k.xi, 40000);
    // r is attained by the library's gap, the brute force's by an explicit pair: both are ≥ the
    // true distance, and after refinement the brute force is within sampling error of it.
    EXPECT_LE(r, b.distance * (1 + 1e-7)) << k.name << ": r_xi exceeds an attained distance";
    EXPECT_GE(r, b.distance * (1 - 2e-5)) << k.name << ": r_xi far below the brute force";
    // The attaining pair really lies on the level sets (HomogeneousNorm, not the ellipsoid
    // formulas).
    const HomogeneousNorm V(k.P);
    EXPECT_NEAR(V(b.x), 1.0, 1e-9) << k.name;
    const double vy = V(b.y);
    EXPECT_TRUE(std::abs(vy - k.xi) < 1e-9 * k.xi || std::abs(vy - 1 / k.xi) < 1e-9) << k.name;
  }
}

TEST(CertificateGains, LevelSetDistanceGuaranteesTheAnnulus) {
  // Every x̂ with V(x̂) = 1 moved by at most r_ξ stays in V ∈ [1/ξ, ξ]; moved by 1.01 r_ξ towards
  // the nearest point of the outer or inner level set, it leaves.
  std::mt19937_64 rng(3);
  for (const Case& k : cases()) {
    const int n = static_cast<int>(k.P.rows());
    const HomogeneousNorm V(k.P);
    const double r = level_set_distance(k.P, k.xi);
    for (int s = 0; s < 20000; ++s) {
      const Vector u = test::random_direction(n, rng);
      const Vector x = u / std::sqrt(u.dot(k.P * u));
      const Vector y = x + r * test::random_direction(n, rng);
      const double v = V(y);
      ASSERT_LE(v, k.xi * (1 + 1e-12)) << k.name;
      ASSERT_GE(v, (1 - 1e-12) / k.xi) << k.name;
    }
    const Brute b = brute_force(k.P, k.xi, 20000);
    const Vector dir = (b.y - b.x).normalized();
    const double far = V(b.x + 1.01 * r * dir), near = V(b.x + 0.99 * r * dir);
    EXPECT_TRUE(far > k.xi || far < 1 / k.xi) << k.name << ": r_xi is not tight";
    EXPECT_TRUE(near <= k.xi && near >= 1 / k.xi) << k.name;
  }
}

TEST(CertificateGains, LevelSetDistanceRejectsBadInput) {
  EXPECT_THROW(level_set_distance(Matrix::Identity(2, 2), 1.0), InputError);
  EXPECT_THROW(level_set_distance(-Matrix::Identity(2, 2), 1.5), InputError);
}

Certificate lmi_certificate() {
  CertificateOptions o;
  o.chi = 1.1;
  return certify(to_design(design_lmi(3, 1.0, 0.5, 1.0)), o);
}

TEST(CertificateGains, XiGainIsTheSoundXi) {
  const Certificate c = lmi_certificate();
  ASSERT_TRUE(c.gains);
  ASSERT_TRUE(c.theorem3);
  EXPECT_GT(c.xi_gain, 1.0);
  EXPECT_LE(c.xi_gain, c.xi);
  EXPECT_LE(c.rhoV_factor_gain, c.rhoV_factor);
  // (cond_B) at a = V/Ψ = ξ_g: max_i (a^{r_i} − 1)² = (ξ_gⁿ − 1)² equals q exactly.
  const double q =
      (c.rho1 - c.rho2 * c.Delta * c.Delta) * std::min(1.0, c.PG_min_eig) / (4 * c.gamma2);
  EXPECT_NEAR(std::pow(std::pow(c.xi_gain, c.n) - 1, 2), q, 1e-9 * q);
  EXPECT_NEAR(c.r_xi, level_set_distance(c.X.inverse(), c.xi_gain), 1e-12 * c.r_xi);
  Eigen::SelfAdjointEigenSolver<Matrix> e(c.X);
  EXPECT_NEAR(c.lambda_max_X, e.eigenvalues().maxCoeff(), 1e-9 * c.lambda_max_X);
}

// e^(1-chi) xi^(chi+1) is computed in logarithms: the product form gave 0 * inf = NaN for a large
// chi ("certify --chi 1e300" printed -nan); chi beyond 1e150 is refused where it is read.
TEST(CertificateGains, ContractionFactorIsFiniteForEveryAdmissibleChi) {
  const Design d = to_design(design_lmi(3, 1.0, 0.5, 1.0));
  CertificateOptions o;
  o.chi = 3.0;
  const Certificate c = certify(d, o);
  ASSERT_TRUE(c.Q_feasible);
  EXPECT_NEAR(c.rhoV_factor, std::exp(1.0 - 3.0) * std::pow(c.xi, 4.0), 1e-13 * c.rhoV_factor);
  EXPECT_NEAR(c.rhoV_factor_gain, std::exp(1.0 - 3.0) * std::pow(c.xi_gain, 4.0),
              1e-13 * c.rhoV_factor_gain);
  for (const double chi : {1e3, 1e100, 1e150}) {
    o.chi = chi;
    const Certificate big = certify(d, o);
    EXPECT_FALSE(std::isnan(big.rhoV_factor)) << chi;
    EXPECT_FALSE(std::isnan(big.rhoV_factor_gain)) << chi;
    // ln ξ < 1 here, so the factor decays with chi: it contracts, as it does at chi = 3.
    ASSERT_LT(std::log(big.xi), 1.0);
    EXPECT_TRUE(big.rhoV_contracts) << chi;
    EXPECT_EQ(certificate_summary(big).find("nan"), std::string::npos) << certificate_summary(big);
  }
  o.chi = 1e300;
  try {
    certify(d, o);
    FAIL() << "chi = 1e300 accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "chi must be a finite number > 1 and <= 1e150, got 1e300");
  }
}

// P and K at the input bound (1e150): nothing overflows, and an SDP that degenerates at that
// scale is reported as Q infeasible (numerical trouble), not as an internal error.
TEST(CertificateGains, DesignAtTheInputBoundIsANumericalVerdictNotACrash) {
  Design d;
  d.kind = "lmi";
  d.n = 2;
  d.K = Vector::Constant(2, -1e150);
  d.P = 1e150 * Matrix::Identity(2, 2);
  d.rho1 = 1.0;
  d.rho2 = 0.5;
  CertificateOptions o;
  o.chi = 1.1;
  o.Delta = 0.5;
  const Certificate c = certify(d, o);
  EXPECT_FALSE(c.Q_feasible);
  EXPECT_FALSE(c.theorem3);
  EXPECT_NE(c.solver_status.find("numerical trouble"), std::string::npos) << c.solver_status;
  EXPECT_TRUE(c.P_positive);  // its eigenvalues did not overflow
  EXPECT_EQ(certificate_summary(c).find("nan"), std::string::npos) << certificate_summary(c);
}

TEST(CertificateGains, RhoDIsMonotoneWithItsLimits) {
  const Certificate c = lmi_certificate();
  const int n = c.n;
  EXPECT_EQ(rho_d(c, 0.0), 0.0);
  double last = 0;
  for (double s = 1e-20; s < 1e10; s *= 1.7) {
    const double v = rho_d(c, s);
    EXPECT_GT(v, last) << s;
    last = v;
  }
  // s → 0: ρ_d(s) = (s/c0)^{1/n} with c0 = min{r_ξ, √α/ξ_gⁿ} (the 1/n-power terms dominate).
  const double c0 = std::min(c.r_xi, std::sqrt(c.alpha) / std::pow(c.xi_gain, n));
  for (double s : {1e-30, 1e-20, 1e-12})
    EXPECT_NEAR(rho_d(c, s), std::pow(s / c0, 1.0 / n), 1e-12 * rho_d(c, s)) << s;
  EXPECT_NEAR(rho_d(c, 1e-24) / rho_d(c, 1e-27), 10.0, 1e-9);  // degree 1/n = 1/3
  // s → ∞: linear, slope max{1/r_ξ, ξ_g/√α}.
  const double slope = std::max(1 / c.r_xi, c.xi_gain / std::sqrt(c.alpha));
  for (double s : {1.0, 1e3, 1e8}) EXPECT_NEAR(rho_d(c, s), slope * s, 1e-12 * slope * s) << s;
  // Not certified: +inf.
  Certificate bad = c;
  bad.Q_feasible = false;
  EXPECT_TRUE(std::isinf(rho_d(bad, 1e-3)));
}

TEST(CertificateGains, RhoDEnforcesTheImplicitConditions) {
  // The implication (eq. rho_d) itself: V(x) = ρ_d(s), |w| ≤ s ⟹ V(x + w) ∈ [V/ξ_g, ξ_g V] and
  // |w| ≤ √α min{V/ξ_g, (V/ξ_g)ⁿ}, for s in both regimes.
  const Certificate c = lmi_certificate();
  const HomogeneousNorm V(c.X.inverse());
  std::mt19937_64 rng(11);
  for (double s : {1e-12, 1e-9, 1e-6, 1e-3, 1.0}) {
    const double v = rho_d(c, s);
    EXPECT_LE(s, std::sqrt(c.alpha) * std::min(v / c.xi_gain, std::pow(v / c.xi_gain, c.n)) *
                     (1 + 1e-12));
    const Matrix D = dilation(c.n, v);
    for (int k = 0; k < 4000; ++k) {
      const Vector u = test::random_direction(c.n, rng);
      const Vector x = D * u / std::sqrt(u.dot(V.P() * u));
      // The worst w are along the last components for V < 1 (D_r(1/V) amplifies them most).
      Vector w = test::random_direction(c.n, rng);
      if (k % 2) w = (w + 4 * Vector::Unit(c.n, c.n - 1)).normalized();
      const double vy = V(x + s * w);
      ASSERT_LE(vy, c.xi_gain * v * (1 + 1e-12)) << s;
      ASSERT_GE(vy, v / c.xi_gain * (1 - 1e-12)) << s;
    }
  }
}

TEST(CertificateGains, RhoDeltaClosedForm) {
  const Certificate c = lmi_certificate();
  EXPECT_EQ(rho_delta(c, 0.0), 0.0);
  const double k = c.kappa_delta;
  // n = 3: max{√κ s, (κ s²)^{1/4}}; small s: the 1/2 power, large: linear.
  EXPECT_NEAR(rho_delta(c, 1e-12), std::pow(k * 1e-24, 0.25), 1e-12);
  EXPECT_NEAR(rho_delta(c, 1e3), std::sqrt(k) * 1e3, 1e-9 * std::sqrt(k) * 1e3);
  double last = 0;
  for (double s = 1e-15; s < 1e6; s *= 3) {
    EXPECT_GT(rho_delta(c, s), last);
    last = rho_delta(c, s);
  }
  // (cond_C) at V = ρ_δ(s): |δ|² ≤ min{V², V^{2(n−1)}}/κ.
  for (double s : {1e-9, 1e-5, 1.0}) {
    const double v = rho_delta(c, s);
    EXPECT_LE(s * s, std::min(v * v, std::pow(v, 2 * (c.n - 1))) / k * (1 + 1e-12));
  }
}

TEST(CertificateGains, UltimateBound) {
  const Certificate c = lmi_certificate();
  const UltimateBound z = certified_ultimate_bound(c, 0, 0);
  EXPECT_EQ(z.V, 0.0);
  EXPECT_EQ(z.x, 0.0);
  double last = 0;
  for (double w = 1e-6; w < 10; w *= 2) {
    const UltimateBound b = certified_ultimate_bound(c, w, 0.01);
    EXPECT_EQ(b.V, std::max(rho_d(c, w), rho_delta(c, 0.01)));
    EXPECT_LE(b.x, b.x_proof * (1 + 1e-12));
    EXPECT_GE(b.x, last);  // constant while ρ_δ(0.01) dominates
    last = b.x;
    // x is the largest |x| on {V ≤ b.V}: attained, up to sampling, by D_r(V) u/√(uᵀPu).
    const HomogeneousNorm V(c.X.inverse());
    std::mt19937_64 rng(5);
    double seen = 0;
    const Matrix D = dilation(c.n, b.V);
    for (int k = 0; k < 2000; ++k) {
      const Vector u = test::random_direction(c.n, rng);
      seen = std::max(seen, (D * u / std::sqrt(u.dot(V.P() * u))).norm());
    }
    EXPECT_LE(seen, b.x * (1 + 1e-12));
    EXPECT_GE(seen, 0.9 * b.x);
  }
  EXPECT_GT(certified_ultimate_bound(c, 1.0, 0.01).x, certified_ultimate_bound(c, 0.5, 0.01).x);
  Certificate bad = c;
  bad.gains = false;
  EXPECT_TRUE(std::isinf(certified_ultimate_bound(bad, 1e-3, 0).x));
}

TEST(CertificateGains, DecayRateOfTheHomogeneousDesignIsRho) {
  for (double rho : {0.5, 2.0}) {
    const Design d = to_design(design_homogeneous(3, rho));
    EXPECT_NEAR(decay_rate(d), rho, 1e-6 * rho);
  }
}

// Max |x| over the second half of a run (the metric ultimate_bound).
struct SecondHalfMax : Observer {
  double t_half, value = 0;
  explicit SecondHalfMax(double t) : t_half(t) {}
  void on_sample(int, const Sample& s) override {
    if (s.t >= t_half) value = std::max(value, s.x.norm());
  }
};

TEST(CertificateGains, SimulatedUltimateBoundLiesBelowTheCertificate) {
  // The n = 3 LMI design with the delayed HOSMC (χ = 1.1, η = 0.1), the paper's d and δ, noise
  // a·rand() per component (|w| < a√3): the empirical bound is below the certified one.
  const Design d = to_design(design_lmi(3, 1.0, 0.5, 1.0));
  const Certificate c = lmi_certificate();
  ASSERT_TRUE(c.gains);
  ControllerSpec cs;
  cs.kind = ControllerKind::kDelayedHosmc;
  cs.K = d.K;
  cs.P = d.P;
  SimulationSpec spec;
  spec.step = 2e-3;
  spec.duration = 10;
  Vector x0(3);
  x0 << 0.1, 1.0, 3.0;
  const double delta_sup = std::hypot(0.03, 0.05);
  double last_cert = 0;
  for (double a : {1e-3, 1e-2, 1e-1}) {
    SignalSpec sig;
    sig.d = "sin(10*t)";
    sig.delta = {"0.03*sin(3*t)", "0.05*cos(5*t)", "0"};
    const std::string w = std::to_string(a) + "*rand()";
    sig.w = {w, w, w};
    const UltimateBound b = certified_ultimate_bound(c, a * std::sqrt(3.0), delta_sup);
    EXPECT_GT(b.x, last_cert);
    last_cert = b.x;
    for (std::uint64_t seed : {1u, 2u}) {
      SignalGenerator g(sig, 3, seed);
      auto ctl = make_controller(cs, spec.step, 3);
      Simulator sim(spec, x0, g, {ctl.get()});
      SecondHalfMax m(spec.duration / 2);
      const auto& st = sim.run(m);
      ASSERT_FALSE(st[0].diverged) << a;
      EXPECT_GT(m.value, 0.0);
      EXPECT_LT(m.value, b.x) << "noise amplitude " << a << ", seed " << seed;
    }
  }
}

TEST(CertificateGains, CertifyCliPrintsTheGainsAndTheBound) {
  const std::string design = std::string(DHOSMC_SOURCE_DIR) + "/examples/paper_lmi_design.json";
  const std::string out = ::testing::TempDir() + "dhosmc_certificate_gains.json";
  const std::string cmd = std::string(DHOSMC_CLI) + " certify " + design +
                          " --chi 1.1 --w-sup 0.01 --delta-sup 0.05 --out " + out + " >/dev/null";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  std::stringstream ss;
  ss << std::ifstream(out).rdbuf();
  const auto j = nlohmann::json::parse(ss.str());
  CertificateOptions o;
  o.chi = 1.1;
  const Certificate c = certify(read_design_file(design), o);
  EXPECT_TRUE(j["gains"]["valid"].get<bool>());
  EXPECT_NEAR(j["gains"]["r_xi"].get<double>(), c.r_xi, 1e-9 * c.r_xi);
  EXPECT_NEAR(j["gains"]["xi_gain"].get<double>(), c.xi_gain, 1e-12);
  const UltimateBound b = certified_ultimate_bound(c, 0.01, 0.05);
  EXPECT_NEAR(j["ultimate_bound"]["x"].get<double>(), b.x, 1e-6 * b.x);
  EXPECT_NEAR(j["ultimate_bound"]["V"].get<double>(), b.V, 1e-9 * b.V);
  EXPECT_TRUE(j.contains("xi") && j.contains("alpha") && j.contains("rho_delta"));  // kept
  std::remove(out.c_str());
}

}  // namespace
}  // namespace dhosmc

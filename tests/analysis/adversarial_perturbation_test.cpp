// The greedy adversary (analysis/adversarial_perturbation.hpp): inside the box, deterministic,
// exact on a loop whose worst case is known by hand, and at least as bad as random noise.
#include "dhosmc/analysis/adversarial_perturbation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "../test_util.hpp"
#include "dhosmc/analysis/run_scenario.hpp"
#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/io/scenario_file.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"

namespace dhosmc {
namespace {

NumericCertificateOptions paper_loop(bool delayed, double scale) {
  NumericCertificateOptions o;
  o.controller = delayed ? NumericController::kDelayedHosmc : NumericController::kHosmc;
  o.v_min = delayed ? 0.0 : 0.1;
  o.chi = 1.1;
  o.eta = 0.1;
  o.w_sup = Vector::Constant(3, 0.1 * scale);
  o.delta_sup = Vector(3);
  o.delta_sup << 0.03 * scale, 0.05 * scale, 0.0;
  o.d_sup = 0.1;
  return o;
}

// The ILF law's loop with V_min and the sups given.
NumericCertificateOptions ilf_loop(double v_min, const Vector& w_sup, const Vector& delta_sup,
                                   double d_sup) {
  NumericCertificateOptions o;
  o.controller = NumericController::kHosmc;
  o.v_min = v_min;
  o.w_sup = w_sup;
  o.delta_sup = delta_sup;
  o.d_sup = d_sup;
  return o;
}

TEST(AdversarialPerturbation, EveryPerturbationIsInsideTheBox) {
  for (bool delayed : {false, true}) {
    NumericCertificateOptions loop = paper_loop(delayed, 1.0);
    loop.w_sup << 0.1, 0.02, 0.3;  // unequal sides: a swapped index would show
    AdversaryOptions o;
    o.duration = 0.5;
    o.levels = {0.5};
    o.directions = 2;
    long calls = 0, at_vertex = 0;
    double max_ratio = 0;
    o.observer = [&](double, const Vector& w, const Vector& delta, double d) {
      ++calls;
      bool vertex = true;
      for (int i = 0; i < 3; ++i) {
        ASSERT_LE(std::abs(w[i]), loop.w_sup[i]);
        ASSERT_LE(std::abs(delta[i]), loop.delta_sup[i]);
        max_ratio = std::max(max_ratio, std::abs(w[i]) / loop.w_sup[i]);
        vertex = vertex && std::abs(w[i]) == loop.w_sup[i];
      }
      ASSERT_LE(std::abs(d), loop.d_sup);
      at_vertex += vertex;
    };
    const AdversarialResult r = adversarial_perturbation(test::paper_K(), test::paper_P(), loop, o);
    EXPECT_EQ(calls, r.steps);
    EXPECT_EQ(r.steps, 3 * 5000);  // two directions and the worst equilibrium
    EXPECT_EQ(max_ratio, 1.0);     // it uses the box's extent
    EXPECT_GT(at_vertex, 0);
  }
}

TEST(AdversarialPerturbation, SameSeedSameBits) {
  for (bool delayed : {false, true}) {
    AdversaryOptions o;
    o.duration = 0.3;
    o.levels = {0.2, 2.0};
    o.directions = 2;
    const auto loop = paper_loop(delayed, 0.1);
    const AdversarialResult a = adversarial_perturbation(test::paper_K(), test::paper_P(), loop, o);
    const AdversarialResult b = adversarial_perturbation(test::paper_K(), test::paper_P(), loop, o);
    ASSERT_EQ(a.runs.size(), 5u);  // 2 levels × 2 directions, the worst equilibrium
    ASSERT_EQ(b.runs.size(), 5u);
    EXPECT_EQ(std::memcmp(&a.max_W, &b.max_W, sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&a.equilibrium_W, &b.equilibrium_W, sizeof(double)), 0);
    for (std::size_t i = 0; i < a.runs.size(); ++i) {
      EXPECT_EQ(std::memcmp(&a.runs[i].max_W, &b.runs[i].max_W, sizeof(double)), 0);
      EXPECT_EQ(std::memcmp(&a.runs[i].max_W_all, &b.runs[i].max_W_all, sizeof(double)), 0);
      EXPECT_EQ(std::memcmp(&a.runs[i].max_x_norm, &b.runs[i].max_x_norm, sizeof(double)), 0);
      EXPECT_EQ(std::memcmp(a.runs[i].x0.data(), b.runs[i].x0.data(), 3 * sizeof(double)), 0);
      // x₀ is on the level asked for.
      if (i < 4) EXPECT_NEAR(a.runs[i].level, i < 2 ? 0.2 : 2.0, 1e-12);
    }
    o.seed = 2;
    const AdversarialResult c = adversarial_perturbation(test::paper_K(), test::paper_P(), loop, o);
    EXPECT_NE(c.runs[0].x0[0], a.runs[0].x0[0]);
  }
}

// The scalar loop of the next two tests: n = 1, P = 4 (V(x) = 2|x|), the ILF law with V_min = 0,
// u = K sign(y)/2, w̄ = 0.2, δ̄ = 0.3, d̄ = 0.4; the adversary's RK4 at h = 1e-3 for 4 s.
struct ScalarLoop {
  Matrix P = Matrix::Constant(1, 1, 4.0);
  Vector K;
  NumericCertificateOptions loop =
      ilf_loop(0.0, Vector::Constant(1, 0.2), Vector::Constant(1, 0.3), 0.4);
  AdversaryOptions o;
  ScalarLoop(double k, std::vector<double> levels, int directions) : K(Vector::Constant(1, k)) {
    o.step = 1e-3;
    o.duration = 4.0;
    o.levels = std::move(levels);
    o.directions = directions;
  }
  AdversarialResult run() const { return adversarial_perturbation(K, P, loop, o); }
};

// While |x| < w̄ the noise can flip sign(y) and push x outwards; beyond w̄, sign(y) = sign(x) and
// ẋ sign(x) ≤ −|K|/√P + d̄ + δ̄ < 0 whatever the perturbation. So the worst-case ultimate bound is
// exactly V = √P w̄ (up to one step's motion), and a greedy adversary must find it.
TEST(AdversarialPerturbation, FindsTheHandComputedWorstCaseOfTheScalarLoop) {
  ScalarLoop s(-3.0, {0.01, 3.0}, 1);  // |K|/√P = 1.5
  const AdversaryOptions& o = s.o;
  const AdversarialResult r = s.run();
  const double bound = 2.0 * 0.2, speed = 1.5 + 0.3 + 0.4;
  EXPECT_GE(r.max_W, bound - 1e-12);
  EXPECT_LE(r.max_W, bound + 2.0 * (2.0 * o.step * speed));
  for (const AdversarialRun& run : r.runs) EXPECT_GE(run.max_W, bound - 1e-12);
  // Without noise the perturbation cannot resist: V → 0 (finite time, to within a step).
  s.loop.w_sup[0] = 0;
  const AdversarialResult z = s.run();
  EXPECT_LE(z.max_W, 2.0 * 2.0 * o.step * speed);
}

// The scalar loop with d̄ + δ̄ > |K|/√P is not robust: beyond w̄ every w gives u = −0.5 sign(x),
// and the worst d, δ push |x| outwards at exactly d̄ + δ̄ − 0.5 = 0.2, so from |x₀| = 1.5
// V(T) = 2 (1.5 + 0.2 T) (RK4 is exact on a constant field). A wrong sign of d or δ decays.
TEST(AdversarialPerturbation, DrivesTheScalarLoopOutwardsAtTheHandComputedRate) {
  const AdversarialResult r = ScalarLoop(-1.0, {3.0}, 2).run();
  ASSERT_EQ(r.runs.size(), 2u);
  for (const AdversarialRun& run : r.runs) {
    EXPECT_NEAR(run.max_W, 2.0 * (1.5 + 0.2 * 4.0), 1e-9);
    EXPECT_NEAR(run.max_W_third, 2.0 * (1.5 + 0.2 * 3.0), 1e-3);  // the last sample before 3T/4
  }
}

// The paper's loop (examples/certificate_check.toml) with its random noise, simulated by the
// project's simulator: the adversary with the same sups reaches a larger V(x) after the transient.
TEST(AdversarialPerturbation, ReachesAtLeastTheRandomNoiseMaximumOnThePaperLoop) {
  struct MaxV final : Observer {
    const HomogeneousNorm V{test::paper_P()};
    double half = 0, max[2] = {0, 0};
    void on_sample(int loop, const Sample& s) override {
      if (s.t >= half) max[loop] = std::max(max[loop], V(s.x));
    }
  };
  const double scale = 0.1;
  for (unsigned seed : {1u, 2u}) {
    Scenario sc = load_scenario(
        std::string(DHOSMC_SOURCE_DIR) + "/examples/certificate_check.toml",
        {"signals.w_scale=" + std::to_string(scale), "signals.delta_scale=" + std::to_string(scale),
         "simulation.duration=4", "simulation.seed=" + std::to_string(seed)});
    MaxV m;
    m.half = 2.0;
    run_scenario(sc, {}, m);
    ASSERT_GT(m.max[0], 0.0);
    for (int loop = 0; loop < 2; ++loop) {  // loop 0: delayed, 1: hosmc (the file's order)
      AdversaryOptions o;
      o.duration = 4.0;
      o.levels = {1.0};
      o.directions = 1;
      const AdversarialResult r = adversarial_perturbation(test::paper_K(), test::paper_P(),
                                                           paper_loop(loop == 0, scale), o);
      EXPECT_GE(r.max_W, m.max[loop]) << "loop " << loop << " seed " << seed;
    }
  }
}

// Every constant vertex perturbation (w, δ, d) of the paper's ILF loop has an equilibrium
// x = (x₁, −δ₁, −δ₂) with u(x + w) = −d (ẋ = 0 row by row), x₁ found here by bisection: each is
// a realizable worst case the adversary must match: the worst has V = 0.95446 at scale 1, above
// the greedy run's 0.93273 (numpy bisections give 0.95446 and 0.93272545 for the greedy's vertex).
TEST(AdversarialPerturbation, AtLeastAsBadAsEveryConstantVertexEquilibrium) {
  const HomogeneousNorm V(test::paper_P());
  const Vector K = test::paper_K();
  const auto loop = paper_loop(false, 1.0);
  const auto u_of = [&](const Vector& y) {  // eq. (HOSM_ctrl) written out, Ψ = max(V(y), V_min)
    const double psi = std::max(V(y), loop.v_min);
    return K[0] * y[0] / (psi * psi * psi) + K[1] * y[1] / (psi * psi) + K[2] * y[2] / psi;
  };
  double worst = 0;
  for (int m = 0; m < 32; ++m) {
    Vector w(3), x(3);
    for (int i = 0; i < 3; ++i) w[i] = (m >> i & 1) ? 0.1 : -0.1;
    const double d1 = (m >> 3 & 1) ? 0.03 : -0.03, d2 = (m >> 4 & 1) ? 0.05 : -0.05;
    for (double d : {-0.1, 0.1}) {
      x << -10.0, -d1, -d2;
      const double f_lo = u_of(x + w) + d;
      x[0] = 10.0;
      ASSERT_LT(f_lo * (u_of(x + w) + d), 0.0);  // K₁ < 0: u falls from + to − in x₁
      double a = -10.0, b = 10.0;
      for (int k = 0; k < 200; ++k) {
        x[0] = 0.5 * (a + b);
        ((u_of(x + w) + d > 0) == (f_lo > 0) ? a : b) = x[0];
      }
      worst = std::max(worst, V(x));
    }
  }
  EXPECT_NEAR(worst, 0.954462, 1e-6);
  AdversaryOptions o;
  o.levels = {1.0};
  o.directions = 1;
  const AdversarialResult r = adversarial_perturbation(K, test::paper_P(), loop, o);
  EXPECT_GE(r.max_W, worst - 1e-9);
  EXPECT_NEAR(r.equilibrium_W, worst, 1e-9);
  EXPECT_EQ(r.equilibria, 64);
  EXPECT_GE(r.greedy_max_W, 0.93272545 - 1e-7);  // the greedy run's own equilibrium
}

// V(y) solved here by bisection in log r on Σ P_ij y_i y_j / r^{(n−i)+(n−j)} = 1 (decreasing in r),
// independently of HomogeneousNorm.
double norm_by_bisection(const Matrix& P, const Vector& y) {
  const int n = static_cast<int>(y.size());
  double lo = std::log(1e-30), hi = std::log(1e30);
  for (int k = 0; k < 80; ++k) {  // 138/2^80: below double's resolution
    const double m = 0.5 * (lo + hi), s = std::exp(-m);
    Vector z(n);  // z = D(e^-m) y
    for (int i = 0; i < n; ++i) z[i] = y[i] * std::pow(s, n - i);
    (z.dot(P * z) > 1 ? lo : hi) = m;
  }
  return std::exp(0.5 * (lo + hi));
}

// n = 4, the homogeneous design (ρ = 1) with small unequal sups: every constant vertex
// perturbation (2⁴ w × 2³ δ₁…₃ × ±(d̄ + δ̄₄)) has an equilibrium x = (x₁, −δ₁, −δ₂, −δ₃) with
// u(x + w) = −d − δ₄, found here with V and u written out (V_min = 0: Ψ = V(y), as for the
// delayed law's constant history, which must give the same equilibria); every perturbation the
// greedy runs apply is inside the box, δ and d at its vertices.
TEST(AdversarialPerturbation, OrderFourEquilibriaAgainstAnIndependentComputation) {
  const HomogeneousDesign hd = design_homogeneous(4, 1.0);
  const int n = 4;
  Vector w_sup(n), delta_sup(n);
  w_sup << 1e-4, 2e-4, 5e-5, 3e-4;
  delta_sup << 2e-4, 1e-4, 3e-4, 1e-4;
  NumericCertificateOptions loop = ilf_loop(0.0, w_sup, delta_sup, 0.01);
  const auto u_of = [&](const Vector& y) {
    const double psi = norm_by_bisection(hd.P, y);
    double u = 0;
    for (int i = 0; i < n; ++i) u += hd.K[i] * y[i] / std::pow(psi, n - i);
    return u;
  };
  double worst = 0;
  Vector worst_x;
  int found = 0;
  for (int mw = 0; mw < 16; ++mw)
    for (int md = 0; md < 8; ++md)
      for (double c : {-1.0, 1.0}) {
        Vector w(n), x(n);
        for (int i = 0; i < n; ++i) w[i] = (mw >> i & 1) ? loop.w_sup[i] : -loop.w_sup[i];
        for (int i = 0; i + 1 < n; ++i)
          x[i + 1] = (md >> i & 1) ? -loop.delta_sup[i] : loop.delta_sup[i];
        const double cc = c * (loop.d_sup + loop.delta_sup[n - 1]);
        const auto g = [&](double x1) {
          x[0] = x1;
          return u_of(x + w) + cc;
        };
        double X = 1.0;
        while (g(-X) * g(X) > 0 && X < 1e6) X *= 2;
        const double g_lo = g(-X);
        ASSERT_LT(g_lo * g(X), 0.0) << mw << " " << md << " " << c;  // K₁ < 0: u falls in x₁
        double a = -X, b = X;
        for (double m = 0.5 * (a + b); m != a && m != b; m = 0.5 * (a + b))
          ((g(m) > 0) == (g_lo > 0) ? a : b) = m;
        x[0] = 0.5 * (a + b);
        ASSERT_LT(std::abs(g(x[0])), 1e-6 * std::abs(cc));  // a root (u is continuous), not a jump
        ++found;
        const double v = norm_by_bisection(hd.P, x);
        if (v > worst) worst = v, worst_x = x;
      }
  ASSERT_EQ(found, 256);
  AdversaryOptions o;
  o.step = 1e-3;
  o.duration = 0.5;
  o.levels = {worst};
  o.directions = 2;
  long calls = 0;
  o.observer = [&](double, const Vector& w, const Vector& delta, double d) {
    ++calls;
    ASSERT_EQ(w.size(), n);
    for (int i = 0; i < n; ++i) {
      ASSERT_LE(std::abs(w[i]), loop.w_sup[i]) << i;
      ASSERT_EQ(std::abs(delta[i]), loop.delta_sup[i]) << i;
    }
    ASSERT_EQ(std::abs(d), loop.d_sup);
  };
  const AdversarialResult r = adversarial_perturbation(hd.K, hd.P, loop, o);
  EXPECT_EQ(r.equilibria, 256);
  EXPECT_NEAR(r.equilibrium_W, worst, 1e-9 * worst);
  ASSERT_EQ(r.equilibrium_x.size(), n);
  EXPECT_LT((r.equilibrium_x - worst_x).norm(), 1e-9 * worst_x.norm());
  EXPECT_EQ(r.runs.size(), 3u);  // two directions and the worst equilibrium
  EXPECT_EQ(calls, r.steps);
  EXPECT_EQ(r.steps, 3 * 500);
  EXPECT_GE(r.max_W, r.equilibrium_W);
  std::printf("n = 4: worst equilibrium V = %.9g (%d), greedy %.9g\n", r.equilibrium_W,
              r.equilibria, r.greedy_max_W);
  // The delayed law's equilibria are the same points (Ψ = V(y) on a constant history).
  loop.controller = NumericController::kDelayedHosmc;
  loop.chi = 1.1;
  loop.eta = 0.1;
  const AdversarialResult rd = adversarial_perturbation(hd.K, hd.P, loop, o);
  EXPECT_EQ(rd.equilibria, 256);
  EXPECT_EQ(rd.equilibrium_W, r.equilibrium_W);
}

// n = 7: the 2^14 constant vertex equilibria are not computed (n ≤ 6): none is reported, no run
// starts from one, the summary says so; the greedy runs still stay inside the box.
TEST(AdversarialPerturbation, OrderSevenSkipsTheEquilibriaAndSaysSo) {
  const HomogeneousDesign hd = design_homogeneous(7, 1.0);
  NumericCertificateOptions loop =
      ilf_loop(0.1, Vector::Constant(7, 1e-4), Vector::Constant(7, 1e-4), 0.01);
  AdversaryOptions o;
  o.step = 1e-3;
  o.duration = 0.05;
  o.levels = {0.5};
  o.directions = 2;
  double worst_ratio = 0;
  o.observer = [&](double, const Vector& w, const Vector& delta, double d) {
    for (int i = 0; i < 7; ++i) {
      worst_ratio = std::max(worst_ratio, std::abs(w[i]) / loop.w_sup[i]);
      ASSERT_LE(std::abs(w[i]), loop.w_sup[i]);
      ASSERT_LE(std::abs(delta[i]), loop.delta_sup[i]);
    }
    ASSERT_LE(std::abs(d), loop.d_sup);
  };
  const AdversarialResult r = adversarial_perturbation(hd.K, hd.P, loop, o);
  EXPECT_EQ(r.equilibria, 0);
  EXPECT_EQ(r.equilibrium_W, 0.0);
  EXPECT_EQ(r.equilibrium_x.size(), 0);
  ASSERT_EQ(r.runs.size(), 2u);  // the two directions only
  EXPECT_EQ(r.steps, 2 * 50);
  EXPECT_EQ(worst_ratio, 1.0);
  EXPECT_EQ(r.max_W, r.greedy_max_W);
  EXPECT_GT(r.max_W, 0.0);
  const std::string s = adversarial_summary(r);
  EXPECT_NE(s.find("constant vertex equilibria not computed (n = 7 > 6)"), std::string::npos) << s;
  // At n = 6 they are: 2^12 perturbations, the summary gives their count.
  const HomogeneousDesign h6 = design_homogeneous(6, 1.0);
  o.observer = nullptr;
  const AdversarialResult r6 = adversarial_perturbation(
      h6.K, h6.P, ilf_loop(0.1, Vector::Constant(6, 1e-4), Vector::Constant(6, 1e-4), 0.01), o);
  EXPECT_GT(r6.equilibria, 0);
  EXPECT_LE(r6.equilibria, 4096);
  EXPECT_NE(adversarial_summary(r6).find("of " + std::to_string(r6.equilibria) +
                                         " constant vertex equilibria"),
            std::string::npos);
}

TEST(AdversarialPerturbation, BadOptionsNameTheField) {
  const auto loop = paper_loop(true, 1.0);
  const auto expect = [&](AdversaryOptions o, const NumericCertificateOptions& l,
                          const std::string& name) {
    try {
      adversarial_perturbation(test::paper_K(), test::paper_P(), l, o);
      ADD_FAILURE() << name;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  };
  AdversaryOptions o;
  o.step = 0;
  expect(o, loop, "step");
  o = {};
  o.step = 3e-4;  // η = 0.1 is not a multiple
  expect(o, loop, "multiple");
  o = {};
  o.levels = {1.0, -1.0};
  expect(o, loop, "levels");
  o = {};
  o.duration = NAN;
  expect(o, loop, "duration");
  auto l = loop;
  l.w_sup = Vector::Constant(2, 0.1);
  expect({}, l, "w_sup");
  l = loop;
  l.d_sup = -1;
  expect({}, l, "d_sup");
}

}  // namespace
}  // namespace dhosmc

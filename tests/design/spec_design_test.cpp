// Designs from a specification (design/spec_design.hpp): max V over a box, the chosen decay rate
// against the settling time and the control bound, the binding specification, the LMI with the
// control-bound constraint, and closed-loop runs from the box's vertices.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <string>

#include "dhosmc/analysis/run_scenario.hpp"
#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/design/lmi_design.hpp"
#include "dhosmc/design/plant_transform.hpp"
#include "dhosmc/design/spec_design.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/io/scenario_file.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"

namespace dhosmc {
namespace {

Vector filled(int n, double v) {
  return Vector::Constant(n, v);
}

Specification spec(int n, double U, double T, const Vector& lo, const Vector& hi) {
  Specification s;
  s.n = n;
  s.u_max = U;
  s.settle = T;
  s.lo = lo;
  s.hi = hi;
  return s;
}

// The vertex maximum computed here, independently of box_maximum (vertices by recursion).
double vertices_max(const HomogeneousNorm& V, const Vector& lo, const Vector& hi, Vector& x,
                    int k) {
  if (k == lo.size()) return V(x);
  x(k) = lo(k);
  const double a = vertices_max(V, lo, hi, x, k + 1);
  x(k) = hi(k);
  return std::max(a, vertices_max(V, lo, hi, x, k + 1));
}

// V is quasi-convex (its sublevel sets are the ellipsoids D_r(c){ξᵀPξ ≤ 1}), so no point of the
// box exceeds the vertex maximum: checked by dense random sampling (interior and faces) for
// boxes that do and do not contain 0, spanning decades, for closed-form and LMI P.
TEST(SpecDesign, BoxMaximumIsAtAVertexDenseBruteForce) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u01(0, 1);
  std::vector<Matrix> Ps = {design_homogeneous(2, 1).P, design_homogeneous(3, 2).P,
                            design_homogeneous(4, 0.5).P, design_lmi(3, 1, 0.5, 1).P};
  for (const Matrix& P : Ps) {
    const int n = static_cast<int>(P.rows());
    const HomogeneousNorm V(P);
    for (int trial = 0; trial < 4; ++trial) {
      Vector lo(n), hi(n);
      for (int k = 0; k < n; ++k) {
        const double scale = std::pow(10.0, 6 * u01(rng) - 3);                // 1e-3 .. 1e3
        lo(k) = scale * (trial % 2 == 0 ? -u01(rng) - 0.1 : 0.2 + u01(rng));  // 0 in or out
        hi(k) = lo(k) + scale * (0.5 + u01(rng));
      }
      const BoxMaximum m = box_maximum(P, lo, hi, 5000);
      Vector x(n);
      const double expected = vertices_max(V, lo, hi, x, 0);
      EXPECT_EQ(m.V, expected);
      EXPECT_NEAR(V(m.vertex), m.V, 0);
      EXPECT_LE(m.residual, 1e-12);
      EXPECT_LE(m.grid_max, m.V * (1 + 1e-12));
      double sampled = 0;
      for (int s = 0; s < 40000; ++s) {
        for (int k = 0; k < n; ++k) x(k) = lo(k) + (hi(k) - lo(k)) * u01(rng);
        if (s % 2) x(s % n) = (s / 2) % 2 ? lo(s % n) : hi(s % n);  // on a face
        sampled = std::max(sampled, V(x));
      }
      EXPECT_LE(sampled, m.V * (1 + 1e-12)) << "n = " << n << " trial " << trial;
      EXPECT_GT(sampled, 0.5 * m.V);  // the sampling does see the large values
    }
  }
}

// The closed form's control bound grows with rho: ∝ rhoⁿ for large rho (the chain's time
// scaling), to a positive limit for small rho; the settling bound max V/rho decreases.
TEST(SpecDesign, ClosedFormBoundScalingWithRho) {
  for (int n = 2; n <= 5; ++n) {
    double last = 0;
    for (double rho : {1e-3, 1e-2, 0.1, 0.5, 1.0, 2.0, 5.0, 20.0}) {
      const HomogeneousDesign d = design_homogeneous(n, rho);
      const double b = ilf_control_bound(d.P, d.K);
      EXPECT_GT(b, last) << "n = " << n << " rho = " << rho;
      last = b;
    }
    if (n <= 4) {  // n = 5 at rho = 100 is not representable in double
      const HomogeneousDesign a = design_homogeneous(n, 10), c = design_homogeneous(n, 100);
      const double ratio = ilf_control_bound(c.P, c.K) / ilf_control_bound(a.P, a.K);
      EXPECT_NEAR(std::log10(ratio), n, 0.02) << "n = " << n;  // ρⁿ: 10ⁿ per decade
    }
    const HomogeneousDesign s = design_homogeneous(n, 1e-4), t = design_homogeneous(n, 1e-3);
    EXPECT_NEAR(ilf_control_bound(s.P, s.K) / ilf_control_bound(t.P, t.K), 1, 0.02);
  }
}

// The closed loop from every vertex of the box: ILF HOSMC (kind hosmc) on the chain, RK4, fine
// step. At t = T the state has reached the origin (V ≤ 1 % of max V) and |u| ≤ U throughout.
struct LoopRun {
  double max_u = 0, V_at_T = 0;
};
LoopRun run_from(const Design& d, const Vector& x0, double T, double h) {
  const int n = d.n;
  std::ostringstream toml;
  toml.precision(17);
  auto arr = [&](const Vector& v) {
    std::ostringstream o;
    o.precision(17);
    o << "[";
    for (int i = 0; i < v.size(); ++i) o << (i ? ", " : "") << v(i);
    o << "]";
    return o.str();
  };
  toml << "[plant]\norder = " << n << "\nx0 = " << arr(x0) << "\n[signals]\nw = [";
  for (int i = 0; i < n; ++i) toml << (i ? ", " : "") << "\"0\"";
  toml << "]\n[simulation]\nstep = " << h << "\nduration = " << T
       << "\nmethod = \"rk4\"\n[output]\nfigures = false\n[[controller]]\nkind = \"hosmc\"\n"
       << "name = \"ilf\"\nK = " << arr(d.K) << "\nP = [";
  for (int i = 0; i < n; ++i) toml << (i ? ", " : "") << arr(d.P.row(i).transpose());
  toml << "]\n";
  const ScenarioFile f = read_scenario_text(toml.str(), "<spec test>", {});
  TraceRecorder rec(f.scenario);
  run_scenario(f.scenario, {}, rec);
  const Trace& tr = rec.traces().at(0);
  LoopRun r;
  for (double u : tr.u) r.max_u = std::max(r.max_u, std::abs(u));
  r.V_at_T = tr.V.back();
  return r;
}

TEST(SpecDesign, ChosenDesignMeetsTheSpecInClosedLoop) {
  struct Case {
    int n;
    double U, T;
    double lo, hi;
  };
  for (const Case& c : {Case{1, 5, 2, -1, 1}, Case{2, 20, 3, -1, 2}, Case{3, 50, 4, -1, 1},
                        Case{4, 200, 6, -0.5, 0.5}}) {
    const Specification s = spec(c.n, c.U, c.T, filled(c.n, c.lo), filled(c.n, c.hi));
    const SpecDesign r = design_spec(s);
    EXPECT_EQ(r.binding, "settle") << "n = " << c.n;
    EXPECT_LE(r.settle_bound, c.T);
    EXPECT_GE(r.settle_bound, c.T * (1 - 1e-6));
    EXPECT_LE(ilf_control_bound(r.design.P, r.design.K), c.U);
    const HomogeneousNorm V(r.design.P);
    const int count = 1 << c.n;
    for (int i = 0; i < count; ++i) {
      Vector x0(c.n);
      for (int k = 0; k < c.n; ++k) x0(k) = (i >> k) & 1 ? c.hi : c.lo;
      const LoopRun run = run_from(r.design, x0, c.T, 1e-4);
      EXPECT_LE(run.max_u, c.U) << "n = " << c.n << " vertex " << i;
      EXPECT_LE(run.max_u, r.control_bound * (1 + 1e-9));
      EXPECT_LE(run.V_at_T, 0.01 * r.vmax.V) << "n = " << c.n << " vertex " << i;
      // V(x0)/rho is the exact settling time of the unperturbed loop: at 0.9 V(x0)/rho it has
      // not yet settled (so the check above is not vacuous).
      if (V(x0) > 0.5 * r.vmax.V) {
        const LoopRun early = run_from(r.design, x0, 0.9 * V(x0) / r.rho, 1e-4);
        EXPECT_GT(early.V_at_T, 0.05 * V(x0));
      }
    }
  }
}

// Loosen one specification and the other binds: with --prefer effort the settling time binds
// (a slightly smaller rho misses T), with --prefer speed the control bound binds (a slightly
// larger rho exceeds U), each checked by an independent design at the neighbouring rho.
TEST(SpecDesign, BindingSpecification) {
  const int n = 3;
  const Vector lo = filled(n, -1), hi = filled(n, 1);
  const SpecDesign e = design_spec(spec(n, 1e4, 2.0, lo, hi));
  EXPECT_EQ(e.binding, "settle");
  {
    const HomogeneousDesign d = design_homogeneous(n, e.rho * (1 - 1e-6));
    EXPECT_GT(box_maximum(d.P, lo, hi, 100).V / d.rho, 2.0);
  }
  SpecOptions speed;
  speed.prefer = SpecPreference::kSpeed;
  const SpecDesign f = design_spec(spec(n, 100, 1e3, lo, hi), speed);
  EXPECT_EQ(f.binding, "control");
  EXPECT_LE(f.control_bound, 100);
  {
    const HomogeneousDesign d = design_homogeneous(n, f.rho * (1 + 1e-6));
    EXPECT_GT(ilf_control_bound(d.P, d.K), 100);
  }
  // Both preferences agree on the feasible range of rho.
  const SpecDesign g = design_spec(spec(n, 100, 3.0, lo, hi));
  const SpecDesign h = design_spec(spec(n, 100, 3.0, lo, hi), speed);
  EXPECT_NEAR(g.rho_control, f.rho, 1e-8 * f.rho);
  EXPECT_NEAR(h.rho_settle, g.rho, 1e-8 * g.rho);
  EXPECT_LT(g.rho, h.rho);
  EXPECT_LT(h.settle_bound, g.settle_bound);
  EXPECT_GT(h.control_bound, g.control_bound);
}

// Infeasible: T too short for U over the box. The message names both bounds and by how much.
TEST(SpecDesign, InfeasibleSaysWhichBoundAndByHowMuch) {
  const int n = 3;
  const Vector lo = filled(n, -1), hi = filled(n, 1);
  try {
    design_spec(spec(n, 10, 0.5, lo, hi));
    FAIL() << "expected infeasible";
  } catch (const NumericalError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("infeasible"), std::string::npos) << m;
    EXPECT_NE(m.find("exceeds --u-max 10 by"), std::string::npos) << m;
    EXPECT_NE(m.find("> --settle 0.5"), std::string::npos) << m;
  }
  // U below the closed form's limit as rho → 0 (≈ 2.33 at n = 3): no rho meets it.
  try {
    design_spec(spec(n, 1, 1e3, lo, hi));
    FAIL() << "expected infeasible";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("meets --u-max 1"), std::string::npos) << e.what();
  }
}

TEST(SpecDesign, OrdersOneToSixAndBoxesOverDecades) {
  for (int n = 1; n <= 6; ++n) {
    Vector lo(n), hi(n);
    for (int k = 0; k < n; ++k) {  // x1 over ±1e3 … the last over ±1e-3·10^(…)
      hi(k) = std::pow(10.0, 3 - 6.0 * k / std::max(1, n - 1));
      lo(k) = -hi(k);
    }
    const Specification s = spec(n, 1e12, 5.0, lo, hi);
    const SpecDesign r = design_spec(s);
    EXPECT_LE(r.settle_bound, 5.0) << n;
    EXPECT_GE(r.settle_bound, 5.0 * (1 - 1e-6)) << n;
    EXPECT_LE(r.control_bound, 1e12);
    EXPECT_TRUE(std::isfinite(r.vmax.V));
    // rho ≈ max V/T with V scaled by the box: V(D_r(λ)x) = λV(x).
    EXPECT_NEAR(r.rho, r.vmax.V / 5.0, 1e-6 * r.rho);
  }
}

// The LMI with [U² Y; Yᵀ X] ⪰ 0: the bound drops below U (it was above), the design certified.
// (ϱ1, ϱ2, Δ) = (2, 1, 0.5): the unconstrained bound b0 is 3.98, 5.60, 7.19 at n = 2, 3, 4 and can
// be lowered by 10 % (at (1, 0.5, 1) by 1 % only).
TEST(SpecDesign, LmiControlBoundConstraint) {
  for (int n : {2, 3, 4}) {
    const LmiDesign free = design_lmi(n, 2, 1, 0.5);
    const double b0 = ilf_control_bound(free.P, free.K);
    for (double f : {0.95, 0.9}) {
      LmiOptions o;
      o.control_bound = f * b0;
      const LmiDesign bounded = design_lmi(n, 2, 1, 0.5, o);
      const double b1 = ilf_control_bound(bounded.P, bounded.K);
      EXPECT_LE(b1, f * b0 * (1 + 1e-8)) << n << " " << f;
      EXPECT_GE(b1, 0.99 * f * b0) << n << " " << f;  // active: the objective wants b0
      EXPECT_TRUE(certify_lmi(bounded.K, bounded.P, bounded.T, 2, 1).ok);
    }
    // Far below: infeasible, refused (never a design above U).
    LmiOptions tight;
    tight.control_bound = 0.6 * b0;
    EXPECT_THROW(design_lmi(n, 2, 1, 0.5, tight), NumericalError) << n;
    // A loose U: the constraint inactive, the bound as without it (to the solver's accuracy).
    LmiOptions loose;
    loose.control_bound = 10 * b0;
    const LmiDesign l = design_lmi(n, 2, 1, 0.5, loose);
    EXPECT_NEAR(ilf_control_bound(l.P, l.K), b0, 0.05 * b0) << n;
    // Default options: no such LMI, the same design as before bit for bit.
    const LmiDesign again = design_lmi(n, 2, 1, 0.5, LmiOptions{});
    EXPECT_EQ(again.K, free.K);
    EXPECT_EQ(again.P, free.P);
  }
}

TEST(SpecDesign, LmiSpecMeetsBothAndReportsTheActiveBound) {
  const int n = 3;
  const Vector lo = filled(n, -1), hi = filled(n, 1);
  SpecOptions o;
  o.method = SpecMethod::kLmi;
  Specification s = spec(n, 1e3, 7.2, lo, hi);
  s.Delta = 0.5;
  const SpecDesign loose = design_spec(s, o);
  EXPECT_EQ(loose.binding, "settle");
  EXPECT_LE(loose.settle_bound, 7.2);
  EXPECT_GE(loose.settle_bound, 0.99 * 7.2);
  EXPECT_EQ(*loose.design.rho1 - *loose.design.rho2 * 0.25, loose.rho);
  EXPECT_GT(loose.control_bound, 6.15);  // 6.18 measured
  // U just below the loose design's bound: the LMI's U constraint is active and the search
  // goes to a larger rho (where the constraint holds, max V/rho falls slowly with rho).
  s.u_max = 6.15;
  const SpecDesign tight = design_spec(s, o);
  EXPECT_LE(tight.control_bound, 6.15 * (1 + 1e-8));
  EXPECT_LE(tight.settle_bound, 7.2);
  EXPECT_GT(tight.rho, loose.rho);
  EXPECT_EQ(tight.binding, "settle+control");
  // U = 6: T = 7.2 is out of reach of this LMI family: infeasible, by how much.
  s.u_max = 6.0;
  try {
    design_spec(s, o);
    FAIL() << "expected infeasible";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("> --settle 7.2 (by"), std::string::npos) << e.what();
  }
}

TEST(SpecDesign, BadSpecificationsNameTheArgument) {
  const Vector lo = filled(2, -1), hi = filled(2, 1);
  auto message = [](const Specification& s, const SpecOptions& o = {}) {
    try {
      design_spec(s, o);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no InputError");
  };
  EXPECT_NE(message(spec(2, 0, 1, lo, hi)).find("--u-max"), std::string::npos);
  EXPECT_NE(message(spec(2, 1, -1, lo, hi)).find("--settle"), std::string::npos);
  EXPECT_NE(message(spec(2, 1, 1, hi, lo)).find("--x0-box x1"), std::string::npos);
  EXPECT_NE(message(spec(3, 1, 1, lo, hi)).find("--x0-box"), std::string::npos);
  EXPECT_NE(message(spec(0, 1, 1, lo, hi)).find("--order"), std::string::npos);
  Specification d = spec(2, 1, 1, lo, hi);
  d.Delta = 1;
  EXPECT_NE(message(d).find("--delta needs --method lmi"), std::string::npos);
  SpecOptions lmi;
  lmi.method = SpecMethod::kLmi;
  EXPECT_NE(message(spec(2, 1, 1, lo, hi), lmi).find("--delta"), std::string::npos);
}

}  // namespace
}  // namespace dhosmc

// The deployment safeguards of the ILF controllers: a floor psi_min on Ψ (delayed HOSMC) and a
// saturation u_max (both ILF laws). Neither is in the paper; inactive they change no bit.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "../test_util.hpp"
#include "dhosmc/control/delayed_hosmc.hpp"
#include "dhosmc/control/hosmc.hpp"
#include "dhosmc/error.hpp"

namespace dhosmc {
namespace {

constexpr double kH = 5e-3;

DelayedHosmcParams delayed(double psi_min = 0.0,
                           double u_max = std::numeric_limits<double>::infinity(), double h = kH) {
  return DelayedHosmcParams{.gains = {test::paper_K(), test::paper_P()},
                            .chi = 1.1,
                            .eta = 20 * h,
                            .psi_min = psi_min,
                            .u_max = u_max,
                            .step = h};
}

// The paper's loop without noise: Euler at h, d = sin 10t; returns the controls.
std::vector<double> closed_loop(Controller& c, double h, double T, double* min_x = nullptr) {
  Vector x = test::paper_x0();
  std::vector<double> u;
  double smallest = std::numeric_limits<double>::infinity();
  const auto steps = static_cast<int>(std::lround(T / h));
  for (int k = 0; k <= steps; ++k) {
    const double t = k * h;
    const double uk = c.step(t, x).u;
    u.push_back(uk);
    if (t >= T / 2) smallest = std::min(smallest, x.lpNorm<Eigen::Infinity>());
    const Vector x0 = x;
    x[0] += h * x0[1];
    x[1] += h * x0[2];
    x[2] += h * (uk + std::sin(10 * t));
  }
  if (min_x) *min_x = smallest;
  return u;
}

// Total variation of u per second over the second half of the run.
double chattering(const std::vector<double>& u, double h) {
  double tv = 0;
  for (std::size_t k = u.size() / 2 + 1; k < u.size(); ++k) tv += std::abs(u[k] - u[k - 1]);
  return tv / (h * static_cast<double>(u.size() / 2));
}

TEST(Safeguards, PsiMinFloorsPsiAndGivesTheLinearLawBelowIt) {
  const double floor = 1e-3;
  DelayedHosmc c(delayed(floor));
  std::mt19937_64 rng(3);
  for (double scale : {1e-300, 1e-60, 1e-15}) {  // V(y) ≈ scale^(1/3) < the floor
    c.reset();
    const Vector y = test::random_direction(3, rng) * scale;
    const ControlSample s = c.step(0.0, y);
    ASSERT_EQ(s.psi, floor) << scale;  // V(y) and the window's term are below the floor
    EXPECT_EQ(s.u, ilf_feedback(test::paper_K(), floor, y)) << scale;
    EXPECT_LE(std::abs(s.u), 1e12 * scale);  // linear in y: no blow-up as y → 0
  }
}

TEST(Safeguards, InactiveSafeguardsChangeNoBit) {
  // Along the paper's loop Ψ stays above 1e-2 over 2 s and |u| below 1e3: a floor of 1e-9 and a
  // saturation of 1e6 must give the same bits as none.
  DelayedHosmc plain(delayed()), guarded(delayed(1e-9, 1e6));
  const std::vector<double> a = closed_loop(plain, kH, 2.0), b = closed_loop(guarded, kH, 2.0);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) ASSERT_EQ(a[k], b[k]) << k;
  Hosmc h1(HosmcParams{.gains = {test::paper_K(), test::paper_P()}, .v_min = 0.1}),
      h2(HosmcParams{.gains = {test::paper_K(), test::paper_P()}, .v_min = 0.1, .u_max = 1e6});
  const std::vector<double> c = closed_loop(h1, kH, 2.0), d = closed_loop(h2, kH, 2.0);
  for (std::size_t k = 0; k < c.size(); ++k) ASSERT_EQ(c[k], d[k]) << k;
}

TEST(Safeguards, UMaxSaturatesAndOtherwiseAgrees) {
  const double u_max = 20.0;  // the paper's loop starts with |u| near 60
  DelayedHosmc plain(delayed()), sat(delayed(0.0, u_max));
  Hosmc hplain(HosmcParams{.gains = {test::paper_K(), test::paper_P()}, .v_min = 0.1}),
      hsat(HosmcParams{.gains = {test::paper_K(), test::paper_P()}, .v_min = 0.1, .u_max = u_max});
  std::mt19937_64 rng(5);
  int saturated = 0;
  for (int k = 0; k < 400; ++k) {
    const Vector y = test::random_direction(3, rng) * std::exp(-0.03 * k) * 3.0;
    for (auto [p, s] : {std::pair<Controller*, Controller*>{&plain, &sat}, {&hplain, &hsat}}) {
      const double free = p->step(k * kH, y).u, limited = s->step(k * kH, y).u;
      ASSERT_LE(std::abs(limited), u_max);
      if (std::abs(free) <= u_max) {
        ASSERT_EQ(free, limited);
      } else {
        ASSERT_EQ(limited, std::copysign(u_max, free));
        ++saturated;
      }
    }
  }
  EXPECT_GT(saturated, 10);
  // A lost measurement is flagged and the last u held (kernel.h), through the saturation too.
  const double last_sat = sat.step(10.0, Vector::Ones(3)).u,
               last_hsat = hsat.step(10.0, Vector::Ones(3)).u;
  Vector y = Vector::Ones(3);
  y[1] = std::numeric_limits<double>::quiet_NaN();
  const ControlSample a = sat.step(10.005, y), b = hsat.step(10.005, y);
  EXPECT_EQ(a.u, last_sat);
  EXPECT_EQ(b.u, last_hsat);
  EXPECT_TRUE(a.status & DHOSMC_STATUS_NONFINITE);
  EXPECT_TRUE(b.status & DHOSMC_STATUS_NONFINITE);
}

// on_nonfinite: a lost measurement gives the last u (hold, the default) or exactly 0 (zero),
// flagged either way, for every discretization; the window is not fed, so the next finite y gives
// the same u under both rules.
TEST(Safeguards, OnNonFiniteHoldsOrZeroesAndTheNextSampleAgrees) {
  const IlfDiscretization kinds[] = {IlfDiscretization::kExplicit, IlfDiscretization::kSemiImplicit,
                                     IlfDiscretization::kConsistent};
  for (const bool delayed_law : {false, true})
    for (const IlfDiscretization dz : kinds) {
      if (delayed_law && dz == IlfDiscretization::kConsistent) continue;
      auto make = [&](fixed::OnNonFinite rule) -> std::unique_ptr<Controller> {
        if (!delayed_law)
          return std::make_unique<Hosmc>(HosmcParams{.gains = {test::paper_K(), test::paper_P()},
                                                     .v_min = 0.1,
                                                     .discretization = dz,
                                                     .step = kH,
                                                     .on_nonfinite = rule});
        DelayedHosmcParams p = delayed();
        p.discretization = dz;
        p.on_nonfinite = rule;
        return std::make_unique<DelayedHosmc>(p);
      };
      auto hold = make(fixed::OnNonFinite::kHold), zero = make(fixed::OnNonFinite::kZero);
      const std::string what =
          std::string(delayed_law ? "delayed " : "hosmc ") + std::to_string(static_cast<int>(dz));
      Vector y = test::paper_x0();
      double t = 0, last = 0;
      for (int k = 0; k < 30; ++k, t += kH) {  // identical while every y is finite
        y *= 0.97;
        const double a = hold->step(t, y).u, b = zero->step(t, y).u;
        ASSERT_EQ(a, b) << what;
        last = a;
      }
      ASSERT_NE(last, 0.0) << what;
      for (const double bad :
           {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
        Vector lost = y;
        lost[0] = bad;
        const ControlSample a = hold->step(t, lost), b = zero->step(t, lost);
        t += kH;
        EXPECT_EQ(a.u, last) << what;
        EXPECT_EQ(b.u, 0.0) << what;
        EXPECT_FALSE(std::signbit(b.u)) << what;
        EXPECT_TRUE(a.status & DHOSMC_STATUS_NONFINITE) << what;
        EXPECT_TRUE(b.status & DHOSMC_STATUS_NONFINITE) << what;
      }
      const double a = hold->step(t, y).u, b = zero->step(t, y).u;
      EXPECT_TRUE(std::isfinite(a)) << what;
      EXPECT_EQ(a, b) << what;
    }
}

TEST(Safeguards, BadValuesAreRefusedNamingTheKey) {
  for (double bad :
       {-1e-3, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    try {
      DelayedHosmc c(delayed(bad));
      ADD_FAILURE() << "psi_min = " << bad << " accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("psi_min", 0), 0u) << e.what();
    }
  }
  for (double bad : {0.0, -5.0, std::numeric_limits<double>::quiet_NaN()}) {
    EXPECT_THROW(DelayedHosmc(delayed(0.0, bad)), InputError) << bad;
    EXPECT_THROW(Hosmc(HosmcParams{.gains = {test::paper_K(), test::paper_P()}, .u_max = bad}),
                 InputError)
        << bad;
  }
}

// Issue 16's observation: with no noise and a fine step, Ψ follows |x| down by dozens of decades
// and the chattering grows as h shrinks; a floor on Ψ stops both.
TEST(Safeguards, PsiMinBoundsTheNoiseFreeCollapseAndItsChattering) {
  const double h = 1e-4, T = 4.0;
  DelayedHosmc plain(delayed(0.0, std::numeric_limits<double>::infinity(), h)),
      floored(delayed(1e-3, std::numeric_limits<double>::infinity(), h));
  double min_plain = 0, min_floored = 0;
  const double tv_plain = chattering(closed_loop(plain, h, T, &min_plain), h);
  const double tv_floored = chattering(closed_loop(floored, h, T, &min_floored), h);
  RecordProperty("tv_plain", std::to_string(tv_plain));
  RecordProperty("tv_floored", std::to_string(tv_floored));
  std::printf(
      "h = 1e-4, no noise: TV(u)/s %.3g without psi_min, %.3g with psi_min = 1e-3; "
      "min |x| over the second half %.3g and %.3g\n",
      tv_plain, tv_floored, min_plain, min_floored);
  EXPECT_LT(tv_floored, tv_plain / 10);
  EXPECT_GT(min_floored, 1e-12);
}

}  // namespace
}  // namespace dhosmc

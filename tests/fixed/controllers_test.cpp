// The fixed-size Hosmc<T, N> and DelayedHosmc<T, N, W> against the dynamic classes on the
// paper's loop of Section 6 (they use different norm solvers, so u agrees to rounding, not bit
// for bit), and float against double.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <vector>

#include "../test_util.hpp"
#include "dhosmc/control/delayed_hosmc.hpp"
#include "dhosmc/control/hosmc.hpp"
#include "dhosmc/fixed/delayed_hosmc.hpp"

namespace dhosmc::fixed {
namespace {

constexpr double kH = 5e-3;
using Y = std::array<double, 3>;

struct Trace {
  std::vector<double> u;
  std::vector<Y> x, y;
};

// Section 6's loop: Euler at h = 5e-3 for T seconds, d = sin 10t, δ = (0.03 sin 3t, 0.05 cos 5t,
// 0), w = 0.1·U[0, 1) per component (one seeded stream), y = x + w; u = control(t, y).
// With `inputs`, y is taken from it instead (the same measurements for two controllers).
Trace paper_loop(const std::function<double(double, const Y&)>& control, double T,
                 const std::vector<Y>* inputs = nullptr) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  Y x = {0.1, 1.0, 3.0};
  Trace r;
  const int steps = static_cast<int>(std::lround(T / kH));
  for (int k = 0; k <= steps; ++k) {
    const double t = k * kH;
    Y y = {x[0] + 0.1 * U(rng), x[1] + 0.1 * U(rng), x[2] + 0.1 * U(rng)};
    if (inputs) y = (*inputs)[k];
    const double u = control(t, y);
    r.u.push_back(u);
    r.x.push_back(x);
    r.y.push_back(y);
    const Y x0 = x;
    x[0] += kH * (x0[1] + 0.03 * std::sin(3 * t));
    x[1] += kH * (x0[2] + 0.05 * std::cos(5 * t));
    x[2] += kH * (u + std::sin(10 * t));
  }
  return r;
}

template <class C>
void fill_design(C& cfg) {
  const Matrix P = test::paper_P();
  const Vector K = test::paper_K();
  for (int i = 0; i < 3; ++i) {
    cfg.K[i] = static_cast<decltype(cfg.K[0] + 0)>(K[i]);
    for (int j = 0; j < 3; ++j) cfg.P[i * 3 + j] = static_cast<decltype(cfg.K[0] + 0)>(P(i, j));
  }
}

struct Variant {
  bool semi_implicit;
  double psi_min, u_max;
};
constexpr Variant kVariants[] = {{false, 0.0, INFINITY}, {true, 1e-3, 60.0}};

template <class T>
using Delayed = DelayedHosmc<T, 3, 32>;

template <class T>
typename Delayed<T>::Config delayed_config(const Variant& v) {
  typename Delayed<T>::Config c;
  fill_design(c);
  c.step = static_cast<T>(kH);
  c.chi = T(1.1);
  c.eta = static_cast<T>(0.1);
  c.psi_min = static_cast<T>(v.psi_min);
  c.u_max = static_cast<T>(v.u_max);
  c.semi_implicit = v.semi_implicit;
  return c;
}

template <class T>
typename Hosmc<T, 3>::Config hosmc_config(const Variant& v) {
  typename Hosmc<T, 3>::Config c;
  fill_design(c);
  c.step = static_cast<T>(kH);
  c.v_min = static_cast<T>(0.1);
  c.u_max = static_cast<T>(v.u_max);
  c.semi_implicit = v.semi_implicit;
  return c;
}

std::function<double(double, const Y&)> dynamic_control(Controller& c) {
  return [&c](double t, const Y& y) { return c.step(t, Eigen::Map<const Vector>(y.data(), 3)).u; };
}

template <class F>
std::function<double(double, const Y&)> fixed_control(F& c) {
  using T = std::remove_cvref_t<decltype(c.K()[0])>;
  return [&c](double t, const Y& y) {
    const std::array<T, 3> yt = {static_cast<T>(y[0]), static_cast<T>(y[1]), static_cast<T>(y[2])};
    const auto s = c.step(t, yt.data());
    EXPECT_EQ(s.status & ~unsigned{kSaturated}, 0u);
    return static_cast<double>(s.u);
  };
}

// max_k |Δu_k| / |u_k| over |u_k| ≥ 1e-9 max|u|, and max_k |Δx_k|∞.
struct Diff {
  double du_rel = 0, dx = 0;
};
Diff compare(const Trace& a, const Trace& b) {
  Diff d;
  double umax = 0;
  for (double u : a.u) umax = std::max(umax, std::abs(u));
  for (std::size_t k = 0; k < a.u.size(); ++k) {
    if (std::abs(a.u[k]) >= 1e-9 * umax)
      d.du_rel = std::max(d.du_rel, std::abs(a.u[k] - b.u[k]) / std::abs(a.u[k]));
    for (int i = 0; i < 3; ++i) d.dx = std::max(d.dx, std::abs(a.x[k][i] - b.x[k][i]));
  }
  return d;
}

TEST(FixedControllers, DelayedHosmcDoubleMatchesTheDynamicClass) {
  for (const Variant& v : kVariants) {
    dhosmc::DelayedHosmc dyn(
        DelayedHosmcParams{.gains = {test::paper_K(), test::paper_P()},
                           .chi = 1.1,
                           .eta = 0.1,
                           .discretization = v.semi_implicit ? IlfDiscretization::kSemiImplicit
                                                             : IlfDiscretization::kExplicit,
                           .psi_min = v.psi_min,
                           .u_max = v.u_max,
                           .step = kH});
    Delayed<double> fix;
    ASSERT_EQ(fix.init(delayed_config<double>(v)), Status::kOk);
    const Trace a = paper_loop(dynamic_control(dyn), 10.0);
    const Trace open = paper_loop(fixed_control(fix), 10.0, &a.y);  // a's measurements
    fix.reset();
    const Trace closed = paper_loop(fixed_control(fix), 10.0);
    const Diff o = compare(a, open), c = compare(a, closed);
    std::printf(
        "[delayed double, semi-implicit %d] same y: max |du|/|u| %.3g; own loop: %.3g, "
        "max |dx| %.3g\n",
        v.semi_implicit, o.du_rel, c.du_rel, c.dx);
    EXPECT_LE(o.du_rel, 5e-12);
    EXPECT_LE(c.dx, 1e-12);
    EXPECT_LT(std::abs(a.x.back()[0]),
              0.1);  // and the loop does converge (x_0(0) = 0.1, x_2(0) = 3)
  }
}

TEST(FixedControllers, HosmcDoubleMatchesTheDynamicClass) {
  for (const Variant& v : kVariants) {
    dhosmc::Hosmc dyn(HosmcParams{.gains = {test::paper_K(), test::paper_P()},
                                  .v_min = 0.1,
                                  .discretization = v.semi_implicit
                                                        ? IlfDiscretization::kSemiImplicit
                                                        : IlfDiscretization::kExplicit,
                                  .u_max = v.u_max,
                                  .step = kH});
    Hosmc<double, 3> fix;
    ASSERT_EQ(fix.init(hosmc_config<double>(v)), Status::kOk);
    const Trace a = paper_loop(dynamic_control(dyn), 10.0);
    const Trace open = paper_loop(fixed_control(fix), 10.0, &a.y);
    fix.reset();
    const Trace closed = paper_loop(fixed_control(fix), 10.0);
    const Diff o = compare(a, open), c = compare(a, closed);
    std::printf(
        "[hosmc double, semi-implicit %d] same y: max |du|/|u| %.3g; own loop: %.3g, "
        "max |dx| %.3g\n",
        v.semi_implicit, o.du_rel, c.du_rel, c.dx);
    EXPECT_LE(o.du_rel, 5e-12);
    EXPECT_LE(c.dx, 1e-12);
  }
}

TEST(FixedControllers, FloatTrajectoriesFollowDouble) {
  for (const Variant& v : kVariants) {
    Delayed<double> d;
    Delayed<float> f;
    Hosmc<double, 3> hd;
    Hosmc<float, 3> hf;
    ASSERT_EQ(d.init(delayed_config<double>(v)), Status::kOk);
    ASSERT_EQ(f.init(delayed_config<float>(v)), Status::kOk);
    ASSERT_EQ(hd.init(hosmc_config<double>(v)), Status::kOk);
    ASSERT_EQ(hf.init(hosmc_config<float>(v)), Status::kOk);
    const Trace a = paper_loop(fixed_control(d), 10.0), b = paper_loop(fixed_control(f), 10.0);
    const Trace ha = paper_loop(fixed_control(hd), 10.0), hb = paper_loop(fixed_control(hf), 10.0);
    f.reset();
    const Trace open = paper_loop(fixed_control(f), 10.0, &a.y);
    const Diff c = compare(a, b), hc = compare(ha, hb);
    double du_open = 0, umax = 0;
    for (std::size_t k = 0; k < a.u.size(); ++k) {
      du_open = std::max(du_open, std::abs(a.u[k] - open.u[k]));
      umax = std::max(umax, std::abs(a.u[k]));
    }
    std::printf(
        "[float vs double, semi-implicit %d] delayed: max |dx| %.3g, same y: max |du| %.3g "
        "(max |u| %.3g); hosmc: max |dx| %.3g\n",
        v.semi_implicit, c.dx, du_open, umax, hc.dx);
    EXPECT_LE(c.dx, 1e-4);
    EXPECT_LE(hc.dx, 1e-4);
    EXPECT_LE(du_open, 5e-6 * umax);
  }
}

}  // namespace
}  // namespace dhosmc::fixed

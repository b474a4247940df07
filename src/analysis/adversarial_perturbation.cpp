#include "dhosmc/analysis/adversarial_perturbation.hpp"

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>

#include "dhosmc/control/delayed_hosmc.hpp"  // delayed_psi
#include "dhosmc/control/hosmc.hpp"          // ilf_feedback
#include "dhosmc/control/window_max.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"

namespace dhosmc {
namespace {

// splitmix64: the same numbers on every platform (std's distributions are not specified).
struct Rng {
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1p-53; }  // [0, 1)
  double normal() {                                                         // Box–Muller
    const double a = 1.0 - uniform(), b = uniform();
    return std::sqrt(-2.0 * std::log(a)) * std::cos(6.283185307179586 * b);
  }
};

double sign_of(double v) {
  return v < 0.0 ? -1.0 : 1.0;  // a zero derivative: either end is as bad
}

// The loop's law at y (Ψ from V(y) and, for the delayed law, the window's past maximum).
struct Law {
  const HomogeneousNorm& V;
  StateVector K;
  bool delayed;
  double v_min, chi;
  // u(y) and V(y) given the window's maximum M_past over the samples before (delayed).
  double u(const StateVector& y, double M_past, double guess, double* Vy) const {
    const double v = V.evaluate(y, guess);
    *Vy = v;
    const double psi =
        delayed ? delayed_psi(v, v > M_past ? v : M_past, chi) : (v > v_min ? v : v_min);
    return ilf_feedback(K, psi, y);
  }
};

// The constant vertex equilibria are 2^(2n) bisections: computed up to this order only.
constexpr int kMaxEquilibriumOrder = 6;

}  // namespace

AdversarialResult adversarial_perturbation(const Vector& K, const Matrix& P,
                                           const NumericCertificateOptions& loop,
                                           const AdversaryOptions& o) {
  const auto t_start = std::chrono::steady_clock::now();
  const HomogeneousNorm V(P);
  const int n = V.order();
  if (K.size() != n)
    raise_error(InputError("K must have " + std::to_string(n) + " entries, got " +
                           std::to_string(K.size())));
  if (loop.w_sup.size() != n || loop.delta_sup.size() != n)
    raise_error(InputError("w_sup and delta_sup must have " + std::to_string(n) + " entries"));
  for (int i = 0; i < n; ++i) {
    checked_number(loop.w_sup[i], "w_sup", NumberRange::non_negative());
    checked_number(loop.delta_sup[i], "delta_sup", NumberRange::non_negative());
  }
  checked_number(loop.d_sup, "d_sup", NumberRange::non_negative());
  const double h = checked_number(o.step, "adversary step", NumberRange::positive());
  const double T = checked_number(o.duration, "adversary duration", NumberRange::positive());
  if (o.levels.empty()) raise_error(InputError("adversary levels must not be empty"));
  for (double r : o.levels) checked_number(r, "adversary levels", NumberRange::positive());
  if (o.directions < 1) raise_error(InputError("adversary directions must be >= 1"));
  if (o.random_candidates < 0) raise_error(InputError("adversary random_candidates must be >= 0"));
  const bool delayed = loop.controller == NumericController::kDelayedHosmc;
  long window = 0;
  if (delayed) {
    checked_number(loop.chi, "chi", NumberRange::above(1.0));
    checked_number(loop.eta, "eta", NumberRange::positive());
    const double q = loop.eta / h;
    window = std::lround(q);
    if (window < 1 || std::abs(q - static_cast<double>(window)) > 1e-9 * q)
      raise_error(InputError("eta (" + format_g6(loop.eta) +
                             ") must be a multiple of the adversary step (" + format_g6(h) + ")"));
  } else {
    checked_number(loop.v_min, "v_min", NumberRange::non_negative());
  }
  const HomogeneousNorm W(o.P_a.size() == 0 ? P : o.P_a);  // validates P_a
  if (W.order() != n)
    raise_error(InputError("P_a must be " + std::to_string(n) + "x" + std::to_string(n)));
  const Law law{V, StateVector(K), delayed, loop.v_min, loop.chi};

  // The fixed candidates of w: the box's vertices (n ≤ 10), its centre and face centres.
  std::vector<StateVector> fixed;
  if (n <= 10) {
    for (unsigned m = 0; m < (1u << n); ++m) {
      StateVector w(n);
      for (int i = 0; i < n; ++i) w[i] = (m >> i & 1u) ? loop.w_sup[i] : -loop.w_sup[i];
      fixed.push_back(w);
    }
  }
  fixed.push_back(StateVector::Zero(n));
  for (int i = 0; i < n; ++i)
    for (double s : {-1.0, 1.0}) {
      StateVector w = StateVector::Zero(n);
      w[i] = s * loop.w_sup[i];
      fixed.push_back(w);
    }
  const int n_random = o.random_candidates + (n > 10 ? 1024 : 0);  // random vertices beyond

  AdversarialResult res;
  // The constant vertex perturbations' equilibria: ẋ = 0 row by row gives x_{i+1} = −δ_i and
  // u(x + w) = −(d + δ_n) =: −c; u is continuous in x₁ (bounded by √(K P⁻¹ Kᵀ)), so a sign
  // change of u + c on [−X, X] brackets x₁. Only d + δ_n matters: c = ±(d̄ + δ̄_n).
  if (n <= kMaxEquilibriumOrder) {
    StateVector xe(n), ye(n);
    for (unsigned mw = 0; mw < (1u << n); ++mw)
      for (unsigned md = 0; md < (1u << (n - 1)); ++md)
        for (double c : {-1.0, 1.0}) {
          for (int i = 0; i + 1 < n; ++i)
            xe[i + 1] = -((md >> i & 1u) ? loop.delta_sup[i] : -loop.delta_sup[i]);
          const double cc = c * (loop.d_sup + loop.delta_sup[n - 1]);
          const auto g = [&](double x1) {
            xe[0] = x1;
            for (int i = 0; i < n; ++i)
              ye[i] = xe[i] + ((mw >> i & 1u) ? loop.w_sup[i] : -loop.w_sup[i]);
            double v = 0;
            return law.u(ye, 0.0, 0.0, &v) + cc;  // M_past = 0: Ψ = V(y) (delayed)
          };
          double X = 1.0, g_lo = g(-X), g_hi = g(X);
          while (!(g_lo * g_hi <= 0) && X < 1e6) X *= 2, g_lo = g(-X), g_hi = g(X);
          if (!(g_lo * g_hi <= 0)) continue;
          double a = -X, b = X;
          for (int k = 0; k < 200 && a < b; ++k) {
            const double m = 0.5 * (a + b);
            if (m == a || m == b) break;
            ((g(m) > 0) == (g_lo > 0) ? a : b) = m;
          }
          // A jump of u (at y = 0 when Ψ can vanish) changes sign without a root: not a rest point.
          if (!(std::abs(g(0.5 * (a + b))) <= 1e-6 * (1.0 + std::abs(cc)))) continue;
          ++res.equilibria;
          const double We = W(xe);
          if (We > res.equilibrium_W) res.equilibrium_W = We, res.equilibrium_x = xe;
        }
  }
  std::vector<Vector> starts;  // (level, direction) runs, then the worst equilibrium
  Rng rng{o.seed};
  const long steps = std::lround(T / h);
  const long half = steps / 2, three_q = (3 * steps) / 4;
  StateVector x(n), k1(n), k2(n), k3(n), k4(n), xs(n), y(n), w(n), wc(n), delta(n), z(n);
  Vector w_out(n), delta_out(n);
  SlidingWindowMax past(delayed ? static_cast<std::size_t>(window) : 1);
  for (double level : o.levels)
    for (int dir = 0; dir < o.directions; ++dir) {
      // x₀ = D(r) z with z a random direction scaled onto zᵀP_a z = 1.
      for (int i = 0; i < n; ++i) z[i] = rng.normal();
      z /= std::sqrt(z.dot(W.P() * z));
      for (int i = 0; i < n; ++i) x[i] = std::pow(level, weight(n, i)) * z[i];
      starts.push_back(x);
    }
  if (res.equilibrium_x.size() == n) starts.push_back(res.equilibrium_x);
  for (const Vector& start : starts) {
    x = start;
    AdversarialRun run;
    run.level = W(x);
    run.x0 = x;
    double guess_V = 0, guess_W = 0;
    past.reset();
    if (delayed) {  // the history x(s) = x₀, w = 0 for s < 0
      const double v0 = V(x);
      for (long j = 0; j < window; ++j) past.push(v0);
    }
    for (long k = 0; k <= steps; ++k) {
      const double t = static_cast<double>(k) * h;
      const double Wx = W.evaluate(x, guess_W);
      guess_W = Wx;
      if (!std::isfinite(Wx)) {
        run.finite = false;
        break;
      }
      if (k >= half) {
        run.max_W = std::max(run.max_W, Wx);
        (k < three_q ? run.max_W_third : run.max_W_fourth) =
            std::max(k < three_q ? run.max_W_third : run.max_W_fourth, Wx);
        run.max_x_norm = std::max(run.max_x_norm, std::sqrt(x.squaredNorm()));
      }
      run.max_W_all = std::max(run.max_W_all, Wx);
      if (k == steps) break;
      // ∇W(x) ∝ D(W⁻¹) P_a z, z = D(W⁻¹) x, by a positive factor: only its signs matter.
      inverse_dilate(Wx > 0 ? Wx : 1.0, x, z);
      const StateVector g = W.P() * z;
      const double s = sign_of(g[n - 1]);
      for (int i = 0; i < n; ++i) delta[i] = sign_of(g[i]) * loop.delta_sup[i];
      const double d = s * loop.d_sup;
      const double M_past = delayed ? past.max() : 0.0;
      double best = -std::numeric_limits<double>::infinity(), V_best = 0, Vy = 0;
      const auto consider = [&](const StateVector& cand) {
        y = x + cand;
        const double su = s * law.u(y, M_past, guess_V, &Vy);
        if (su > best) best = su, w = cand, V_best = Vy;
      };
      for (const StateVector& c : fixed) consider(c);
      for (int j = 0; j < n_random; ++j) {
        for (int i = 0; i < n; ++i)
          wc[i] = j < o.random_candidates ? (2.0 * rng.uniform() - 1.0) * loop.w_sup[i]
                                          : (rng.next() >> 63 ? 1.0 : -1.0) * loop.w_sup[i];
        consider(wc);
      }
      guess_V = V_best;
      if (o.observer) {
        w_out = w;
        delta_out = delta;
        o.observer(t, w_out, delta_out, d);
      }
      if (delayed) past.push(V_best);  // V(y(t_k)) joins the window
      const double M = delayed ? past.max() : 0.0;
      // RK4 with w, δ, d held and u evaluated at every stage (the continuous law).
      const auto f = [&](const StateVector& xv, StateVector& out) {
        y = xv + w;
        double v = 0;
        const double u = law.u(y, M, guess_V, &v);
        for (int i = 0; i + 1 < n; ++i) out[i] = xv[i + 1] + delta[i];
        out[n - 1] = u + d + delta[n - 1];
      };
      f(x, k1);
      xs = x + 0.5 * h * k1;
      f(xs, k2);
      xs = x + 0.5 * h * k2;
      f(xs, k3);
      xs = x + h * k3;
      f(xs, k4);
      x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      ++res.steps;
    }
    if (!run.finite) run.max_W = std::numeric_limits<double>::infinity();
    if (res.worst_run < 0 || run.max_W > res.greedy_max_W) {
      res.greedy_max_W = run.max_W;
      res.worst_run = static_cast<int>(res.runs.size());
    }
    res.max_x_norm = std::max(res.max_x_norm, run.max_x_norm);
    res.runs.push_back(run);
  }
  res.max_W = std::max(res.greedy_max_W, res.equilibrium_W);
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return res;
}

std::string adversarial_summary(const AdversarialResult& r) {
  char line[320];
  std::string s;
  std::snprintf(line, sizeof line,
                "adversary: max V %.6g, of the greedy runs after the transient %.6g (max |x| "
                "%.6g; %zu runs, %ld RK4 steps, %.3g s), ",
                r.max_W, r.greedy_max_W, r.max_x_norm, r.runs.size(), r.steps, r.seconds);
  s += line;
  const long n = r.runs.empty() ? 0 : static_cast<long>(r.runs[0].x0.size());
  if (n > kMaxEquilibriumOrder)  // skipped: say so rather than "of 0 equilibria"
    std::snprintf(line, sizeof line, "constant vertex equilibria not computed (n = %ld > %d)\n", n,
                  kMaxEquilibriumOrder);
  else
    std::snprintf(line, sizeof line, "of %d constant vertex equilibria %.6g\n", r.equilibria,
                  r.equilibrium_W);
  s += line;
  if (r.worst_run >= 0) {
    const AdversarialRun& w = r.runs[static_cast<std::size_t>(r.worst_run)];
    std::snprintf(line, sizeof line,
                  "  worst run from V = %.6g: max V %.6g on [T/2, 3T/4), %.6g on [3T/4, T]\n",
                  w.level, w.max_W_third, w.max_W_fourth);
    s += line;
  }
  return s;
}

}  // namespace dhosmc

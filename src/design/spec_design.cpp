#include "dhosmc/design/spec_design.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/design/plant_transform.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"

namespace dhosmc {
namespace {

std::string num(double v) {
  char s[32];
  std::snprintf(s, sizeof s, "%.6g", v);
  return s;
}

// The box's vertex i (bit k of i: hi_k, else lo_k).
Vector vertex(const Vector& lo, const Vector& hi, long i) {
  Vector v(lo.size());
  for (Eigen::Index k = 0; k < lo.size(); ++k) v(k) = (i >> k) & 1 ? hi(k) : lo(k);
  return v;
}

double vertex_maximum(const HomogeneousNorm& V, const Vector& lo, const Vector& hi, Vector* arg) {
  const long count = 1L << lo.size();
  double best = -1;
  for (long i = 0; i < count; ++i) {
    const Vector x = vertex(lo, hi, i);
    const double v = V(x);
    if (v > best) {
      best = v;
      if (arg) *arg = x;
    }
  }
  return best;
}

// One design of the search at decay rate rho (nullopt: none can be computed there).
struct Candidate {
  Design design;
  double rho = 0, vmax = 0, settle = 0, bound = 0;
};

// The range of rho searched: the closed form's is wide (cheap designs); the LMI's is 10^±4 about
// the first guess (each design is an SDP, and far out the certificate fails anyway).
constexpr double kRhoMin = 1e-9, kRhoMax = 1e9, kLmiSpan = 1e4;
constexpr double kBindingShare = 0.99;  // a spec met within 1 % binds

}  // namespace

BoxMaximum box_maximum(const Matrix& P, const Vector& lo, const Vector& hi, long grid_budget) {
  const int n = static_cast<int>(P.rows());
  if (lo.size() != n || hi.size() != n)
    throw InputError("--x0-box must give all " + std::to_string(n) + " states, got " +
                     std::to_string(lo.size()));
  for (int k = 0; k < n; ++k)
    if (!(std::isfinite(lo(k)) && std::isfinite(hi(k)) && lo(k) < hi(k)))
      throw InputError("--x0-box x" + std::to_string(k + 1) + ": lo < hi (finite) required, got " +
                       num(lo(k)) + ":" + num(hi(k)));
  const HomogeneousNorm V(P);
  BoxMaximum m;
  m.V = vertex_maximum(V, lo, hi, &m.vertex);
  m.residual = std::abs(V.Q(m.V, m.vertex));
  // The grid: m per axis with mⁿ ≤ budget (at least the vertices).
  int per_axis = 2;
  while (std::pow(per_axis + 1.0, n) <= static_cast<double>(grid_budget)) ++per_axis;
  long total = 1;
  for (int k = 0; k < n; ++k) total *= per_axis;
  Vector x(n);
  m.grid_max = 0;
  for (long i = 0; i < total; ++i) {
    long r = i;
    for (int k = 0; k < n; ++k) {
      const int j = static_cast<int>(r % per_axis);
      r /= per_axis;
      // Exact end points (the vertices are grid points).
      x(k) = j == per_axis - 1 ? hi(k) : lo(k) + (hi(k) - lo(k)) * j / (per_axis - 1);
    }
    m.grid_max = std::max(m.grid_max, V(x));
  }
  m.grid_points = total;
  if (!(m.grid_max <= m.V * (1 + 1e-9)))
    throw NumericalError("max V over the box: the grid's " + num(m.grid_max) +
                         " exceeds the vertices' " + num(m.V));
  return m;
}

SpecDesign design_spec(const Specification& s, const SpecOptions& o) {
  const int n = s.n;
  // 2ⁿ vertices per design of the search, and neither design is written in double beyond
  // n = 12 (design_homogeneous refuses n ≥ 13 for rho ≥ 0.5; design_lmi is tested to 12).
  if (n < 1 || n > kMaxSpecOrder)
    throw InputError("--order must be in 1.." + std::to_string(kMaxSpecOrder) +
                     " for design spec, got " + std::to_string(n));
  checked_number(s.u_max, "--u-max", NumberRange::positive());
  checked_number(s.settle, "--settle", NumberRange::positive());
  const bool lmi = o.method == SpecMethod::kLmi;
  if (!lmi && s.Delta != 0)
    throw InputError(
        "--delta needs --method lmi (the closed form's dV/dt = -rho holds for d = 0 only)");
  if (lmi) {
    if (s.Delta == 0)
      throw InputError("--delta (the bound on |d| of Theorem 1) is required for --method lmi");
    checked_number(s.Delta, "--delta", NumberRange::positive());
  }
  if (s.lo.size() != n || s.hi.size() != n)
    throw InputError("--x0-box must give all " + std::to_string(n) + " states x1..x" +
                     std::to_string(n) + ", got " + std::to_string(s.lo.size()));
  for (int k = 0; k < n; ++k) {
    const std::string key = "--x0-box x" + std::to_string(k + 1);
    checked_number(s.lo(k), key);
    checked_number(s.hi(k), key);
    if (!(s.lo(k) < s.hi(k)))
      throw InputError(key + ": lo < hi required, got " + num(s.lo(k)) + ":" + num(s.hi(k)));
  }

  int designs = 0, computed = 0;
  auto candidate = [&](double rho) -> std::optional<Candidate> {
    ++designs;
    Candidate c;
    c.rho = rho;
    try {
      if (lmi) {
        LmiOptions lo = o.lmi;
        lo.control_bound = s.u_max;
        c.design = to_design(design_lmi(n, 2 * rho, rho / (s.Delta * s.Delta), s.Delta, lo));
      } else {
        c.design = to_design(design_homogeneous(n, rho));
      }
    } catch (const NumericalError&) {
      return std::nullopt;  // not representable / not certified at this rho
    }
    ++computed;
    const HomogeneousNorm V(c.design.P);
    c.vmax = vertex_maximum(V, s.lo, s.hi, nullptr);
    c.settle = c.vmax / rho;
    c.bound = ilf_control_bound(c.design.P, c.design.K);
    return c;
  };
  const double tol = lmi ? 5e-3 : 1e-9;  // relative width of the final bracket of rho
  double rho_min = kRhoMin, rho_max = kRhoMax;

  // Smallest rho with ok(rho) (false below, true above) or largest (true below, false above),
  // geometric bisection from rho0; `stop` ends the expansion at a missing design (the LMI: a
  // larger rho stays infeasible).
  auto search = [&](double rho0, bool smallest,
                    const std::function<bool(const std::optional<Candidate>&)>& ok,
                    bool stop_on_missing) -> std::optional<Candidate> {
    std::optional<Candidate> c = candidate(rho0);
    const double toward_ok = smallest ? 2.0 : 0.5;  // the direction in which ok becomes true
    double good = 0, bad = 0;
    std::optional<Candidate> best;
    if (ok(c)) {
      good = rho0;
      best = c;
      for (double r = rho0 / toward_ok;; r /= toward_ok) {
        if (r < rho_min || r > rho_max) return best;  // ok over the whole range
        std::optional<Candidate> d = candidate(r);
        if (!ok(d)) {
          bad = r;
          break;
        }
        good = r;
        best = d;
      }
    } else {
      bad = rho0;
      for (double r = rho0 * toward_ok;; r *= toward_ok) {
        if (r < rho_min || r > rho_max) return std::nullopt;
        std::optional<Candidate> d = candidate(r);
        if (ok(d)) {
          good = r;
          best = d;
          break;
        }
        if (!d && stop_on_missing) return std::nullopt;
        if (!d && c) {
          // The step went past the rho up to which designs can be computed (the closed form
          // from n ≈ 6): look for an ok rho between the last design and r before going on.
          double in = bad, out = r;
          for (int i = 0; i < 30 && !best; ++i) {
            const double mid = std::sqrt(in * out);
            std::optional<Candidate> e = candidate(mid);
            if (ok(e)) {
              good = mid;
              best = e;
            } else if (e) {
              in = mid;
            } else {
              out = mid;
            }
          }
          if (best) {
            bad = in;
            break;
          }
        }
        bad = r;
        c = d;
      }
    }
    while (std::max(good, bad) / std::min(good, bad) > 1 + tol) {
      const double mid = std::sqrt(good * bad);
      std::optional<Candidate> d = candidate(mid);
      if (ok(d)) {
        good = mid;
        best = d;
      } else {
        bad = mid;
      }
    }
    return best;
  };

  // The first guess: max V of the rho = 1 design over the box (max V changes little with rho).
  double rho0 = 1;
  if (std::optional<Candidate> c1 = candidate(1.0))
    rho0 = std::clamp(c1->settle / s.settle, 1e-6, 1e6);
  if (lmi) {
    rho_min = rho0 / kLmiSpan;
    rho_max = rho0 * kLmiSpan;
  }
  auto meets_settle = [&](const std::optional<Candidate>& c) { return c && c->settle <= s.settle; };
  auto meets_control = [&](const std::optional<Candidate>& c) { return c && c->bound <= s.u_max; };
  std::optional<Candidate> at_settle, at_control;
  bool searched_control = false;
  auto find_control = [&](double from) {
    if (!searched_control) at_control = search(from, false, meets_control, false);
    searched_control = true;
  };
  if (o.prefer == SpecPreference::kEffort) {
    at_settle = search(rho0, true, meets_settle, lmi);
    if (!lmi) find_control(at_settle ? at_settle->rho : rho0);
  } else {
    find_control(rho0);
    at_settle = search(at_control ? at_control->rho : rho0, true, meets_settle, lmi);
  }
  std::optional<Candidate> chosen = o.prefer == SpecPreference::kEffort ? at_settle : at_control;
  auto feasible = [&](const std::optional<Candidate>& c) {
    return meets_settle(c) && meets_control(c);
  };
  if (!feasible(chosen)) {
    find_control(at_settle ? at_settle->rho : rho0);
    // The other end may meet both where the preferred search stopped short (e.g. at the edge
    // of the rho for which the closed form can be computed).
    const std::optional<Candidate> other =
        o.prefer == SpecPreference::kEffort ? at_control : at_settle;
    if (feasible(other)) chosen = other;
  }
  if (!feasible(chosen)) {
    if (computed == 0)
      throw NumericalError("no " + std::string(lmi ? "LMI" : "homogeneous") + " design for n = " +
                           std::to_string(n) + " could be computed for any rho tried in [" +
                           num(rho_min) + ", " + num(rho_max) + "]");
    std::vector<std::string> parts;
    if (at_settle && !meets_control(at_settle))
      parts.push_back(
          "the settling time --settle " + num(s.settle) +
          " over the box needs rho >= " + num(at_settle->rho) +
          ", where the a-priori control bound sqrt(K P^-1 K^T) = " + num(at_settle->bound) +
          " exceeds --u-max " + num(s.u_max) + " by " + num(at_settle->bound - s.u_max) + " (" +
          num(100 * (at_settle->bound / s.u_max - 1)) + " %)");
    if (at_control && !meets_settle(at_control))
      parts.push_back("the largest rho within --u-max, " + num(at_control->rho) +
                      ", has the settling bound max V/rho = " + num(at_control->settle) +
                      " > --settle " + num(s.settle) + " (by " +
                      num(at_control->settle - s.settle) + ", " +
                      num(100 * (at_control->settle / s.settle - 1)) + " %)");
    const std::string range = "no rho in [" + num(rho_min) + ", " + num(rho_max) + "]";
    if (!at_control)
      parts.push_back(
          range + " meets --u-max " + num(s.u_max) +
          (lmi ? " (the LMI with [U^2 Y; Y' X] >= 0 is infeasible or not certified)" : ""));
    if (!at_settle)
      parts.push_back(range + " for which a design could be computed meets --settle " +
                      num(s.settle));
    std::string why = "infeasible: ";
    for (std::size_t i = 0; i < parts.size(); ++i) why += (i ? "; " : "") + parts[i];
    throw NumericalError(why + "; nothing written");
  }

  SpecDesign r;
  r.design = chosen->design;
  r.rho = chosen->rho;
  r.vmax = box_maximum(r.design.P, s.lo, s.hi, o.grid_budget);
  r.settle_bound = r.vmax.V / r.rho;
  r.control_bound = ilf_control_bound(r.design.P, r.design.K);
  // The checks of what is returned: recomputed, not taken from the search.
  if (!(r.settle_bound <= s.settle) || !(r.control_bound <= s.u_max * (1 + 1e-8)))
    throw NumericalError("the chosen design (rho = " + num(r.rho) + ") fails its check: settling " +
                         num(r.settle_bound) + " (<= " + num(s.settle) + "), control bound " +
                         num(r.control_bound) + " (<= " + num(s.u_max) + ")");
  const bool settle_binds = r.settle_bound >= kBindingShare * s.settle;
  const bool control_binds = r.control_bound >= kBindingShare * s.u_max;
  r.binding = settle_binds && control_binds ? "settle+control"
              : settle_binds                ? "settle"
              : control_binds               ? "control"
                                            : "none";
  r.rho_settle = at_settle ? at_settle->rho : 0;
  r.rho_control = at_control ? at_control->rho : 0;
  r.designs = designs;
  return r;
}

}  // namespace dhosmc

#include "dhosmc/design/spec_design.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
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

const auto num = format_g6;

// The box's vertex i (bit k of i: hi_k, else lo_k).
Vector vertex(const Vector& lo, const Vector& hi, long i) {
  Vector v(lo.size());
  for (Eigen::Index k = 0; k < lo.size(); ++k) v(k) = (i >> k) & 1 ? hi(k) : lo(k);
  return v;
}

// V at z = T x (T empty: the chain, z = x).
double v_at(const HomogeneousNorm& V, const Matrix& T, const Vector& x) {
  if (T.size() == 0) return V(x);
  const Vector z = T * x;
  return V(z);
}

double vertex_maximum(const HomogeneousNorm& V, const Vector& lo, const Vector& hi, const Matrix& T,
                      Vector* arg) {
  const long count = 1L << lo.size();
  double best = -1;
  for (long i = 0; i < count; ++i) {
    const Vector x = vertex(lo, hi, i);
    const double v = v_at(V, T, x);
    if (v > best) {
      best = v;
      if (arg) *arg = x;
    }
  }
  return best;
}

// D_r(c) = diag(c^n, …, c): the dilation of the chain (weights r_i = n − i + 1).
Vector dilation_diagonal(int n, double c) {
  Vector d(n);
  for (int i = 0; i < n; ++i) d(i) = std::pow(c, n - i);
  return d;
}

// max{|aᵀz| : V(z) ≤ c} = max{|aᵀD_r(c)ξ| : ξᵀPξ ≤ 1} = √(wᵀP⁻¹w), w = D_r(c)a.
double linear_form_maximum(const Matrix& P, const Vector& a, double c) {
  const Vector w = dilation_diagonal(static_cast<int>(a.size()), c).cwiseProduct(a);
  const Eigen::LLT<Matrix> llt(P);
  if (llt.info() != Eigen::Success) throw NumericalError("design spec: P is not positive definite");
  const Vector y = llt.solve(w);
  const double m = std::sqrt(std::max(0.0, w.dot(y)));
  if (m == 0) return 0;
  // Checked at the maximizer ξ* = P⁻¹w/m (Cauchy–Schwarz in the P inner product): ξ*ᵀPξ* = 1
  // and wᵀξ* = m.
  const Vector xi = y / m;
  if (!(std::abs(xi.dot(P * xi) - 1) <= 1e-9 && std::abs(w.dot(xi) - m) <= 1e-9 * m))
    throw NumericalError("design spec: max |a^T z| over the level set fails its check (" +
                         format_g6(xi.dot(P * xi)) + ", " + format_g6(w.dot(xi) / m) + ")");
  return m;
}

// One design of the search at decay rate rho (nullopt: none can be computed there).
struct Candidate {
  Design design;
  double rho = 0, vmax = 0, settle = 0, v_bound = 0, bound = 0;
  std::optional<SpecNoise> noise;  // computed when needed (an SDP)
};

// The range of rho searched: the closed form's is wide (cheap designs); the LMI's is 10^±4 about
// the first guess (each design is an SDP, and far out the certificate fails anyway). Grid points
// per decade of the scan.
constexpr double kRhoMin = 1e-9, kRhoMax = 1e9, kLmiSpan = 1e4;
constexpr int kClosedFormPerDecade = 4, kLmiPerDecade = 2;
constexpr double kBindingShare = 0.99;  // a spec met within 1 % binds
// Δ of the closed form's certificate when no d acts (the chain): certify needs Δ > 0, and its
// bounds only improve as Δ decreases (Δ enters through ϱ1 − ϱ2Δ² alone).
constexpr double kClosedFormCertificateDelta = 1e-9;

}  // namespace

BoxMaximum box_maximum(const Matrix& P, const Vector& lo, const Vector& hi, long grid_budget,
                       const Matrix& T) {
  const int n = static_cast<int>(P.rows());
  if (lo.size() != n || hi.size() != n)
    throw InputError("--x0-box must give all " + std::to_string(n) + " states, got " +
                     std::to_string(lo.size()));
  if (T.size() != 0 && (T.rows() != n || T.cols() != n))
    throw InputError("box_maximum: T must be " + std::to_string(n) + "x" + std::to_string(n));
  for (int k = 0; k < n; ++k)
    if (!(std::isfinite(lo(k)) && std::isfinite(hi(k)) && lo(k) < hi(k)))
      throw InputError("--x0-box x" + std::to_string(k + 1) + ": lo < hi (finite) required, got " +
                       num(lo(k)) + ":" + num(hi(k)));
  const HomogeneousNorm V(P);
  BoxMaximum m;
  m.V = vertex_maximum(V, lo, hi, T, &m.vertex);
  m.residual = std::abs(T.size() == 0 ? V.Q(m.V, m.vertex) : V.Q(m.V, Vector(T * m.vertex)));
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
    m.grid_max = std::max(m.grid_max, v_at(V, T, x));
  }
  m.grid_points = total;
  if (!(m.grid_max <= m.V * (1 + 1e-9)))
    throw NumericalError("max V over the box: the grid's " + num(m.grid_max) +
                         " exceeds the vertices' " + num(m.V));
  return m;
}

namespace {

// Theorem 3 for design d under |w| ≤ s.w_sup (in x): certify() as `dhosmc certify` runs it, the
// noise carried to z = T x, the bound carried back to x.
SpecNoise spec_noise(const Design& d, const Specification& s, const std::optional<ChainForm>& f,
                     bool identity) {
  SpecNoise r;
  r.w_sup = *s.w_sup;
  r.w_sup_z = r.w_sup;
  if (f && !identity) {
    r.w_sup_z = Eigen::JacobiSVD<Matrix>(f->T).singularValues()(0) * r.w_sup;
    r.d_from_noise = (f->T.transpose() * f->a).norm() * r.w_sup;
  } else if (f) {
    r.d_from_noise = f->a.norm() * r.w_sup;
  }
  CertificateOptions o;
  o.chi = s.chi;
  // The closed form has no Δ of its own: the d that acts, the noise's (kClosedFormCertificateDelta
  // when none). An LMI design keeps its Δ, which must cover that d.
  if (d.kind == "homogeneous")
    o.Delta = r.d_from_noise > 0 ? r.d_from_noise : kClosedFormCertificateDelta;
  const double inf = std::numeric_limits<double>::infinity();
  r.bound = {inf, inf, inf};
  r.ultimate_x = inf;
  try {
    r.certificate = certify(d, o);
  } catch (const Error& e) {  // e.g. ϱ1 ≤ ϱ2Δ² at this design
    r.why = std::string("no certificate: ") + e.what();
    return r;
  }
  const Certificate& c = r.certificate;
  if (!c.gains) {
    r.why = c.Q_feasible ? "the certificate's rho_V does not contract (chi too small for xi_g)"
                         : "Theorem 3's matrix inequality Q <= 0 is infeasible";
    return r;
  }
  if (r.d_from_noise > c.Delta) {
    r.why = "the plant's cancellation of a^T T y adds |d| <= " + num(r.d_from_noise) +
            " > Delta = " + num(c.Delta);
    return r;
  }
  r.bound = certified_ultimate_bound(c, r.w_sup_z, 0.0);
  if (f && !identity && std::isfinite(r.bound.V)) {
    // max{|T⁻¹z| : V(z) ≤ V_b} = √λmax(T⁻¹ D X D T⁻ᵀ), D = D_r(V_b): {V ≤ V_b} = D{ξᵀPξ ≤ 1}.
    const Vector D = dilation_diagonal(s.n, r.bound.V);
    const Matrix M = f->T_inv * D.asDiagonal() * c.X * D.asDiagonal() * f->T_inv.transpose();
    const double l =
        Eigen::SelfAdjointEigenSolver<Matrix>(M, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
    r.ultimate_x = std::sqrt(std::max(0.0, l));
  } else {
    r.ultimate_x = r.bound.x;
  }
  r.certified = std::isfinite(r.ultimate_x);
  if (!r.certified) r.why = "the ultimate bound is not finite";
  return r;
}

}  // namespace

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
  if (s.w_sup) {
    checked_number(*s.w_sup, "--w-sup", NumberRange::non_negative());
    checked_number(s.chi, "--chi", NumberRange::above(1.0));
  }
  if (s.ultimate) {
    if (!s.w_sup) throw InputError("--ultimate needs --w-sup (the noise it is certified for)");
    checked_number(*s.ultimate, "--ultimate", NumberRange::positive());
  }
  // The plant: its Brunovsky form (refused with the reason: plant.A / plant.b). chain_form gives
  // T = I exactly for a plant already in that form: then no product by T is formed, so such a
  // plant gives the chain's design bit for bit.
  std::optional<ChainForm> form;
  bool identity = true;
  Matrix T;  // empty: z = x
  if (s.A.size() != 0 || s.b.size() != 0) {
    form = chain_form(s.A, s.b);
    if (s.A.rows() != n)
      throw InputError("--order " + std::to_string(n) + " does not match the plant's order " +
                       std::to_string(s.A.rows()));
    identity = form->T == Matrix::Identity(n, n);
    if (!identity) T = form->T;
  }

  int designs = 0, computed = 0;
  std::map<double, std::optional<Candidate>> cache;  // the scan and the bisections meet
  auto candidate = [&](double rho) -> std::optional<Candidate>& {
    auto [it, fresh] = cache.try_emplace(rho);
    if (!fresh) return it->second;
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
      return it->second;  // not representable / not certified at this rho
    }
    ++computed;
    const HomogeneousNorm V(c.design.P);
    c.vmax = vertex_maximum(V, s.lo, s.hi, T, nullptr);
    c.settle = c.vmax / rho;
    c.v_bound = ilf_control_bound(c.design.P, c.design.K);
    c.bound = c.v_bound;
    if (form) {
      // u = (v − aᵀz)/β; V(z(t)) ≤ V_max along the nominal loop.
      const double part = linear_form_maximum(c.design.P, form->a, c.vmax);
      c.bound = (c.v_bound + part) / std::abs(form->beta);
    }
    it->second = std::move(c);
    return it->second;
  };
  auto noise = [&](std::optional<Candidate>& c) -> const SpecNoise& {
    if (!c->noise) c->noise = spec_noise(c->design, s, form, identity);
    return *c->noise;
  };
  auto meets_settle = [&](const std::optional<Candidate>& c) { return c && c->settle <= s.settle; };
  auto meets_control = [&](const std::optional<Candidate>& c) { return c && c->bound <= s.u_max; };
  auto meets_ultimate = [&](std::optional<Candidate>& c) {
    return !s.ultimate || (c && noise(c).certified && noise(c).ultimate_x <= *s.ultimate);
  };
  auto feasible = [&](std::optional<Candidate>& c) {
    return meets_settle(c) && meets_control(c) && meets_ultimate(c);
  };
  const double tol = lmi ? 5e-3 : 1e-9;  // relative width of the final bracket of rho
  double rho_min = kRhoMin, rho_max = kRhoMax, rho0 = 1;
  // The first guess: max V of the rho = 1 design over the box (max V changes little with rho).
  if (lmi) {
    if (const std::optional<Candidate>& c1 = candidate(1.0))
      rho0 = std::clamp(c1->settle / s.settle, 1e-6, 1e6);
    rho_min = rho0 / kLmiSpan;
    rho_max = rho0 * kLmiSpan;
  }
  // The scan: rho_min·10^{k/m} (rho_max the last); for the LMI also rho0·2^j, the points from
  // which a doubling search would bracket the settling time: on the LMI's floor (an active
  // U-LMI) max V/rho hovers about T and windows that meet it can be narrower than 10^{1/2}.
  const int per_decade = lmi ? kLmiPerDecade : kClosedFormPerDecade;
  const int decades = static_cast<int>(std::lround(std::log10(rho_max / rho_min) * per_decade));
  std::vector<double> grid(decades + 1);
  for (int k = 0; k <= decades; ++k)
    grid[k] =
        k == decades ? rho_max : rho_min * std::pow(10.0, static_cast<double>(k) / per_decade);
  if (lmi) {
    for (double r = rho0 * 2; r < rho_max; r *= 2) grid.push_back(r);
    for (double r = rho0 / 2; r > rho_min; r /= 2) grid.push_back(r);
    std::sort(grid.begin(), grid.end());
  }
  const int K = static_cast<int>(grid.size()) - 1;
  // Bisection between a rho where ok holds and one where it does not (either order), to the
  // relative width tol: the end where it holds. Needs no monotonicity: it ends at a change of ok.
  auto bisect = [&](double good, double bad, const auto& ok) {
    while (std::max(good, bad) / std::min(good, bad) > 1 + tol) {
      const double mid = std::sqrt(good * bad);
      if (ok(candidate(mid)))
        good = mid;
      else
        bad = mid;
    }
    return good;
  };
  // The smallest (first = true) or largest rho of the grid where ok holds, refined toward the
  // neighbour where it does not; 0 when it holds nowhere on the grid.
  auto edge = [&](bool first, const auto& ok) -> double {
    for (int i = 0; i <= K; ++i) {
      const int k = first ? i : K - i;
      if (!ok(candidate(grid[k]))) continue;
      const int j = first ? k - 1 : k + 1;
      return j < 0 || j > K ? grid[k] : bisect(grid[k], grid[j], ok);
    }
    return 0.0;
  };
  const bool effort = o.prefer == SpecPreference::kEffort;
  // Both ends for the closed form; the LMI (an SDP per design) locates the other end only when
  // needed.
  double rho_settle = !lmi || effort ? edge(true, meets_settle) : 0.0;
  double rho_control = !lmi || !effort ? edge(false, meets_control) : 0.0;
  double chosen = edge(effort, feasible);
  // A window that meets all may lie between two grid points before the chosen one (from the
  // preferred end), where the preferred end's own bound (T for effort, U for speed) changes: the
  // LMI's max V/rho is not monotone on its floor (an active U-LMI). Each such grid interval is
  // bisected on that bound, in order from the preferred end, and its crossing taken when it meets
  // all. The closed form's bounds change once: the interval of rho_settle / rho_control, cached.
  {
    const auto& own = [&](std::optional<Candidate>& c) {
      return effort ? meets_settle(c) : meets_control(c);
    };
    for (int i = 0; i < K; ++i) {
      const int a = effort ? i : K - i, b = effort ? i + 1 : K - i - 1;  // a before b
      if (chosen != 0 && (effort ? grid[b] > chosen : grid[b] < chosen)) break;
      const bool at_a = own(candidate(grid[a])), at_b = own(candidate(grid[b]));
      if (at_a == at_b) continue;
      const double r = at_a ? bisect(grid[a], grid[b], own) : bisect(grid[b], grid[a], own);
      if ((chosen == 0 || (effort ? r < chosen : r > chosen)) && feasible(candidate(r))) {
        chosen = r;
        break;
      }
    }
  }
  // No grid point meets all: the two ends, located to tol, may (a window narrower than a step).
  if (chosen == 0) {
    if (rho_settle == 0) rho_settle = edge(true, meets_settle);
    if (rho_control == 0) rho_control = edge(false, meets_control);
    const double ends[2] = {effort ? rho_settle : rho_control, effort ? rho_control : rho_settle};
    for (double r : ends)
      if (chosen == 0 && r > 0 && feasible(candidate(r))) chosen = r;
  }
  if (chosen == 0) {
    if (computed == 0)
      throw NumericalError("no " + std::string(lmi ? "LMI" : "homogeneous") + " design for n = " +
                           std::to_string(n) + " could be computed for any rho tried in [" +
                           num(rho_min) + ", " + num(rho_max) + "]");
    const std::optional<Candidate> none;
    const std::optional<Candidate>& at_settle = rho_settle > 0 ? candidate(rho_settle) : none;
    const std::optional<Candidate>& at_control = rho_control > 0 ? candidate(rho_control) : none;
    const std::string control_name = form ? "the a-priori bound on the plant's |u|"
                                          : "the a-priori control bound sqrt(K P^-1 K^T)";
    std::vector<std::string> parts;
    if (at_settle && !meets_control(at_settle))
      parts.push_back("the settling time --settle " + num(s.settle) +
                      " over the box needs rho >= " + num(at_settle->rho) + ", where " +
                      control_name + " = " + num(at_settle->bound) + " exceeds --u-max " +
                      num(s.u_max) + " by " + num(at_settle->bound - s.u_max) + " (" +
                      num(100 * (at_settle->bound / s.u_max - 1)) + " %)");
    if (at_control && !meets_settle(at_control))
      // (Above it, no design could be computed: the closed form beyond its range at large n.)
      parts.push_back(
          std::string(candidate(rho_control * (1 + 2 * tol))
                          ? "the largest rho within --u-max, "
                          : "the largest rho within --u-max for which a design "
                            "could be computed, ") +
          num(at_control->rho) + ", has the settling bound max V/rho = " + num(at_control->settle) +
          " > --settle " + num(s.settle) + " (by " + num(at_control->settle - s.settle) + ", " +
          num(100 * (at_control->settle / s.settle - 1)) + " %)");
    const std::string range = "no rho in [" + num(rho_min) + ", " + num(rho_max) + "]";
    if (!at_control)
      parts.push_back(
          range + " meets --u-max " + num(s.u_max) +
          (lmi ? " (the LMI with [U^2 Y; Y' X] >= 0 is infeasible or not certified)" : ""));
    if (!at_settle)
      parts.push_back(range + " for which a design could be computed meets --settle " +
                      num(s.settle));
    if (parts.empty() && s.ultimate) {
      // Settling time and U are met somewhere: the certified ultimate bound is not.
      const Candidate* best = nullptr;
      std::string why;
      // Over the grid and the two ends (each an SDP: not every point of the bisections).
      std::vector<double> tried(grid);
      tried.push_back(rho_settle);
      tried.push_back(rho_control);
      for (double rho : tried) {
        if (rho <= 0) continue;  // an end not found
        std::optional<Candidate>& c = candidate(rho);
        if (!meets_settle(c) || !meets_control(c)) continue;
        const SpecNoise& z = noise(c);
        if (z.certified && (!best || z.ultimate_x < best->noise->ultimate_x)) best = &*c;
        if (!z.certified && why.empty()) why = z.why;
      }
      if (best)
        parts.push_back(
            "the smallest certified ultimate bound limsup |x| over the rho of the "
            "scan that meet --settle and --u-max (" +
            num(rho_settle) + " to " + num(rho_control) + ") is " + num(best->noise->ultimate_x) +
            " at rho = " + num(best->rho) + ", > --ultimate " + num(*s.ultimate) + " (by " +
            num(best->noise->ultimate_x - *s.ultimate) + ", " +
            num(100 * (best->noise->ultimate_x / *s.ultimate - 1)) + " %)");
      else
        parts.push_back(
            "no rho meeting --settle and --u-max has Theorem 3's certificate for "
            "--w-sup " +
            num(*s.w_sup) + " (chi = " + num(s.chi) + "): " + why);
    }
    std::string why = "infeasible: ";
    for (std::size_t i = 0; i < parts.size(); ++i) why += (i ? "; " : "") + parts[i];
    throw NumericalError(why + "; nothing written");
  }

  std::optional<Candidate>& pick = candidate(chosen);
  SpecDesign r;
  r.design = pick->design;
  r.rho = pick->rho;
  r.vmax = box_maximum(r.design.P, s.lo, s.hi, o.grid_budget, T);
  r.settle_bound = r.vmax.V / r.rho;
  r.v_bound = ilf_control_bound(r.design.P, r.design.K);
  r.control_bound = r.v_bound;
  if (form) {
    r.plant = form;
    r.plant_residual = chain_form_residual(*form, s.A, s.b);
    const double part = linear_form_maximum(r.design.P, form->a, r.vmax.V);
    r.u_plant = part / std::abs(form->beta);
    r.control_bound = (r.v_bound + part) / std::abs(form->beta);
  }
  if (s.w_sup) r.noise = spec_noise(r.design, s, form, identity);
  // The checks of what is returned: recomputed, not taken from the search.
  if (!(r.settle_bound <= s.settle) || !(r.control_bound <= s.u_max * (1 + 1e-8)))
    throw NumericalError("the chosen design (rho = " + num(r.rho) + ") fails its check: settling " +
                         num(r.settle_bound) + " (<= " + num(s.settle) + "), control bound " +
                         num(r.control_bound) + " (<= " + num(s.u_max) + ")");
  if (s.ultimate && !(r.noise->certified && r.noise->ultimate_x <= *s.ultimate))
    throw NumericalError("the chosen design (rho = " + num(r.rho) +
                         ") fails its check: certified ultimate bound " + num(r.noise->ultimate_x) +
                         " (<= " + num(*s.ultimate) + ")");
  std::vector<std::string> binds;
  if (r.settle_bound >= kBindingShare * s.settle) binds.push_back("settle");
  if (r.control_bound >= kBindingShare * s.u_max) binds.push_back("control");
  if (s.ultimate && r.noise->ultimate_x >= kBindingShare * *s.ultimate) binds.push_back("ultimate");
  r.binding = binds.empty() ? "none" : binds[0];
  for (std::size_t i = 1; i < binds.size(); ++i) r.binding += "+" + binds[i];
  r.rho_settle = rho_settle;
  r.rho_control = rho_control;
  r.designs = designs;
  return r;
}

}  // namespace dhosmc

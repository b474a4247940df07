#include "dhosmc/analysis/certificate_curves.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>

#include "dhosmc/design/certificate.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/sim/signals.hpp"
#include "dhosmc/sim/simulator.hpp"

namespace dhosmc {
namespace {

std::string short_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// The grid leaves the controller as it is at the first point (its design file included).
bool same_controller(const ControllerSpec& a, const ControllerSpec& b) {
  return a.kind == b.kind && a.K == b.K && a.P == b.P && a.chi == b.chi && a.eta == b.eta &&
         a.design.path == b.design.path;
}

// The design certify() takes for a controller: its design file's, else K and P inline with ρ =
// decay_rate (certify's homogeneous default then).
Design controller_design(const ControllerSpec& cs, int n) {
  Design d;
  d.n = n;
  d.K = cs.K;
  d.P = cs.P;
  if (!cs.design.path.empty()) {
    d.kind = cs.design.kind;
    d.T = cs.design.T;
    d.rho = cs.design.rho;
    d.rho1 = cs.design.rho1;
    d.rho2 = cs.design.rho2;
    d.Delta = cs.design.Delta;
    return d;
  }
  d.kind = "inline";
  const double rate = decay_rate(d);
  if (rate > 0) d.rho = rate;
  return d;
}

}  // namespace

std::vector<ReferenceCurve> certificate_curves(const std::vector<SweepPoint>& points, int seeds,
                                               const std::vector<CurveAxis>& all_axes,
                                               std::vector<std::string>* notes) {
  std::vector<ReferenceCurve> curves;
  auto note = [&](const std::string& s) {
    if (notes) notes->push_back(s);
  };
  std::vector<const CurveAxis*> axes;  // the noise scales the certificate's bound depends on
  for (const CurveAxis& a : all_axes)
    if (a.key == "signals.w_scale" || a.key == "signals.delta_scale") axes.push_back(&a);
  if (axes.empty() || points.empty()) return curves;
  const Scenario& base = points.front().scenario;
  const int n = base.order;

  // sup |w|, |δ|, |d| per point, replaying the simulator's calls of the signal generator.
  const int replays = std::min(seeds, 8);
  std::vector<double> w_sup(points.size(), 0.0), delta_sup(points.size(), 0.0);
  double d_sup = 0;
  for (std::size_t p = 0; p < points.size(); ++p) {
    const Scenario& sc = points[p].scenario;
    const SimulationSpec& sim = sc.simulation;
    SignalGenerator g(sc.signals, n, sim.seed);
    const std::int64_t steps = step_count(sim);
    const StageTimes stages = stage_times(sim);
    StateVector delta(n), w(n);
    double d = 0;
    for (int si = 0; si < replays; ++si) {
      g.reseed(run_seed(sim.seed, si));
      for (std::int64_t k = 0; k <= steps; ++k) {
        const double t = static_cast<double>(k) * sim.step;
        g.disturbances(t, d, delta);
        g.noise(w);
        w_sup[p] = std::max(w_sup[p], w.norm());
        delta_sup[p] = std::max(delta_sup[p], delta.norm());
        d_sup = std::max(d_sup, std::abs(d));
        if (k == steps) break;
        for (int i = 1; i < stages.count; ++i) {
          g.disturbances(stages.at(t, i), d, delta);
          delta_sup[p] = std::max(delta_sup[p], delta.norm());
          d_sup = std::max(d_sup, std::abs(d));
        }
      }
    }
  }

  for (std::size_t c = 0; c < base.controllers.size(); ++c) {
    const ControllerSpec& cs = base.controllers[c];
    if (cs.kind != ControllerKind::kDelayedHosmc) continue;
    const std::string who = "controller \"" + cs.name + "\"";
    bool fixed = true;
    for (const SweepPoint& p : points)
      fixed = fixed && same_controller(p.scenario.controllers[c], cs);
    if (!fixed) {
      note("no Theorem 3 curve for " + who + ": the grid changes the controller");
      continue;
    }
    const Design d = controller_design(cs, n);
    CertificateOptions o;
    o.chi = cs.chi;
    o.Delta = d.Delta && *d.Delta >= d_sup ? *d.Delta : std::max(d_sup, 1e-12);
    Certificate cert;
    try {
      cert = certify(d, o);
    } catch (const std::exception& e) {
      note("no Theorem 3 curve for " + who + ": certify: " + e.what());
      continue;
    }
    if (!cert.theorem3 || !cert.gains) {
      note("no Theorem 3 curve for " + who + ": its design does not meet Theorem 3's conditions " +
           "(dhosmc certify with --chi " + short_number(cs.chi) + ")");
      continue;
    }
    for (const CurveAxis* axis : axes) {
      const std::vector<double>& x = axis->values;
      if (x.empty()) continue;  // not numbers: no curve
      std::vector<double> y(x.size(), 0.0);
      for (std::size_t p = 0; p < points.size(); ++p) {
        const int v = axis->point_value[p];
        y[v] = std::max(y[v], certified_ultimate_bound(cert, w_sup[p], delta_sup[p]).x);
      }
      std::vector<std::size_t> order(x.size());
      for (std::size_t v = 0; v < x.size(); ++v) order[v] = v;
      std::stable_sort(order.begin(), order.end(), [&](auto i, auto j) { return x[i] < x[j]; });
      ReferenceCurve r{
          axis->key, "ultimate_bound", "Theorem 3 certificate (" + cs.name + ")", {}, {}};
      for (std::size_t v : order)
        if (std::isfinite(y[v])) r.x.push_back(x[v]), r.y.push_back(y[v]);
      curves.push_back(std::move(r));
    }
  }
  if (curves.empty())
    note(
        "no Theorem 3 certificate curve: no delayed-hosmc controller with a design that meets "
        "Theorem 3");
  return curves;
}

}  // namespace dhosmc

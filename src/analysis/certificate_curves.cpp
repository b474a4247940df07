#include "dhosmc/analysis/certificate_curves.hpp"

#include "dhosmc/analysis/controller_design.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>

#include "dhosmc/design/certificate.hpp"
#include "dhosmc/design/numeric_certificate.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"
#include "dhosmc/sim/signals.hpp"
#include "dhosmc/sim/simulator.hpp"

namespace dhosmc {
namespace {

// The grid leaves the controller as it is at the first point (its design file included).
bool same_controller(const ControllerSpec& a, const ControllerSpec& b) {
  return a.kind == b.kind && a.K == b.K && a.P == b.P && a.chi == b.chi && a.eta == b.eta &&
         a.design.path == b.design.path;
}

// sup |w|, |δ|, |d| per point, replaying the simulator's calls of the signal generator for the
// first min(seeds, 8) run seeds: Euclidean (Theorem 3) and per component (the numeric certificate).
struct SignalSups {
  std::vector<double> w, delta, d;
  std::vector<Vector> w_i, delta_i;
};

SignalSups replay_sups(const std::vector<SweepPoint>& points, int seeds) {
  const int n = points.front().scenario.order;
  const int replays = std::min(seeds, 8);
  SignalSups s;
  s.w.assign(points.size(), 0.0);
  s.delta.assign(points.size(), 0.0);
  s.d.assign(points.size(), 0.0);
  s.w_i.assign(points.size(), Vector::Zero(n));
  s.delta_i.assign(points.size(), Vector::Zero(n));
  for (std::size_t p = 0; p < points.size(); ++p) {
    const Scenario& sc = points[p].scenario;
    const SimulationSpec& sim = sc.simulation;
    SignalGenerator g(sc.signals, n, sim.seed);
    const std::int64_t steps = step_count(sim);
    const StageTimes stages = stage_times(sim);
    StateVector delta(n), w(n);
    double d = 0;
    auto disturbances = [&](double t) {
      g.disturbances(t, d, delta);
      s.delta[p] = std::max(s.delta[p], delta.norm());
      s.d[p] = std::max(s.d[p], std::abs(d));
      s.delta_i[p] = s.delta_i[p].cwiseMax(delta.cwiseAbs());
    };
    for (int si = 0; si < replays; ++si) {
      g.reseed(run_seed(sim.seed, si));
      for (std::int64_t k = 0; k <= steps; ++k) {
        const double t = static_cast<double>(k) * sim.step;
        disturbances(t);
        g.noise(w);
        s.w[p] = std::max(s.w[p], w.norm());
        s.w_i[p] = s.w_i[p].cwiseMax(w.cwiseAbs());
        if (k == steps) break;
        for (int i = 1; i < stages.count; ++i) disturbances(stages.at(t, i));
      }
    }
  }
  return s;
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
  const SignalSups sups = replay_sups(points, seeds);
  const std::vector<double>&w_sup = sups.w, &delta_sup = sups.delta;
  const double d_sup = *std::max_element(sups.d.begin(), sups.d.end());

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
           "(dhosmc certify with --chi " + format_g6(cs.chi) + ")");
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

namespace {

// Why the numeric certificate's loop is not the scenario's, or "".
std::string numeric_mismatch(const Scenario& sc, const ControllerSpec& cs) {
  if (sc.plant.kind != PlantKind::kChain) return "the plant is not the chain of integrators";
  if (!sc.actuator.identity()) return "the scenario has an actuator limit or delay";
  if (!sc.sensor.identity()) return "the scenario quantizes the measurement";
  if (!sc.reference.r.empty()) return "the scenario tracks a reference";
  if (cs.observer.kind != ObserverKind::kNone) return "the controller has an observer";
  if (std::isfinite(cs.u_max)) return "the controller has u_max";
  if (cs.kind == ControllerKind::kHosmc && std::isfinite(cs.v_max))
    return "the controller has v_max";
  if (cs.kind == ControllerKind::kDelayedHosmc && cs.psi_min != 0.0)
    return "the controller has psi_min";
  return "";
}

}  // namespace

std::vector<ReferenceCurve> numeric_certificate_curves(const std::vector<SweepPoint>& points,
                                                       int seeds,
                                                       const std::vector<CurveAxis>& all_axes,
                                                       std::vector<std::string>* notes,
                                                       AnalysisNorm analysis) {
  std::vector<ReferenceCurve> curves;
  auto note = [&](const std::string& s) {
    if (notes) notes->push_back(s);
  };
  std::vector<const CurveAxis*> axes;
  for (const CurveAxis& a : all_axes)
    if ((a.key == "signals.w_scale" || a.key == "signals.delta_scale") && !a.values.empty())
      axes.push_back(&a);
  if (axes.empty() || points.empty()) return curves;
  const Scenario& base = points.front().scenario;
  std::vector<std::size_t> which;
  for (std::size_t c = 0; c < base.controllers.size(); ++c) {
    const ControllerSpec& cs = base.controllers[c];
    if (cs.kind != ControllerKind::kHosmc && cs.kind != ControllerKind::kDelayedHosmc) continue;
    const std::string who = "controller \"" + cs.name + "\"";
    bool fixed = true;
    std::string mismatch;
    for (const SweepPoint& p : points) {
      fixed = fixed && same_controller(p.scenario.controllers[c], cs) &&
              p.scenario.controllers[c].v_min == cs.v_min;
      if (mismatch.empty()) mismatch = numeric_mismatch(p.scenario, p.scenario.controllers[c]);
    }
    if (!fixed)
      note("no numeric certificate curve for " + who + ": the grid changes the controller");
    else if (!mismatch.empty())
      note("no numeric certificate curve for " + who + ": " + mismatch);
    else
      which.push_back(c);
  }
  if (which.empty()) return curves;
  const SignalSups sups = replay_sups(points, seeds);
  for (std::size_t c : which) {
    const ControllerSpec& cs = base.controllers[c];
    NumericCertificateOptions o;
    o.analysis = analysis;
    if (cs.kind == ControllerKind::kHosmc) {
      o.controller = NumericController::kHosmc;
      o.v_min = cs.v_min;
    } else {
      o.controller = NumericController::kDelayedHosmc;
      o.chi = cs.chi;
      o.eta = cs.eta;
    }
    // One certificate per point; a point's value is NaN when it is not certified.
    std::vector<double> bound(points.size(), std::numeric_limits<double>::quiet_NaN());
    for (std::size_t p = 0; p < points.size(); ++p) {
      o.w_sup = sups.w_i[p];
      o.delta_sup = sups.delta_i[p];
      o.d_sup = sups.d[p];
      try {
        const NumericCertificate nc = numeric_certificate(cs.K, cs.P, o);
        if (nc.certified)
          bound[p] = nc.x_norm_max;
        else
          note("numeric certificate for controller \"" + cs.name + "\" at point " +
               std::to_string(p) + ": " + nc.reason);
      } catch (const std::exception& e) {
        note("numeric certificate for controller \"" + cs.name + "\" at point " +
             std::to_string(p) + ": " + e.what());
      }
    }
    for (const CurveAxis* axis : axes) {
      const std::vector<double>& x = axis->values;
      std::vector<double> y(x.size(), 0.0);
      for (std::size_t p = 0; p < points.size(); ++p) {
        const int v = axis->point_value[p];
        // An uncertified point leaves its grid value without a bound (NaN stays NaN).
        y[v] = std::isnan(bound[p]) || std::isnan(y[v]) ? NAN : std::max(y[v], bound[p]);
      }
      std::vector<std::size_t> order(x.size());
      for (std::size_t v = 0; v < x.size(); ++v) order[v] = v;
      std::stable_sort(order.begin(), order.end(), [&](auto i, auto j) { return x[i] < x[j]; });
      const char* norm = analysis == AnalysisNorm::kDesign ? "" : ", W";
      ReferenceCurve r{axis->key,
                       "ultimate_bound",
                       "numeric certificate" + std::string(norm) + " (" + cs.name + ")",
                       {},
                       {}};
      for (std::size_t v : order)
        if (std::isfinite(y[v])) r.x.push_back(x[v]), r.y.push_back(y[v]);
      if (!r.x.empty()) curves.push_back(std::move(r));
    }
  }
  return curves;
}

}  // namespace dhosmc

// Theorem 3's certified ultimate bound (design/certificate.hpp) and the numeric ISS certificate
// (design/numeric_certificate.hpp) as reference curves on a sweep's figures: what a certificate
// promises, drawn against what the runs measured.
#pragma once

#include <string>
#include <vector>

#include "dhosmc/analysis/sweep.hpp"
#include "dhosmc/design/numeric_certificate.hpp"

namespace dhosmc {

/// A reference curve drawn on the figure of `metric` against `key` (e.g. Theorem 3's ISS
/// certificate for ultimate_bound against signals.w_scale, from the design engineer).
struct ReferenceCurve {
  std::string key, metric, title;
  std::vector<double> x, y;
};

/// One swept key of a sweep: its grid values as numbers (empty when one of them is not a
/// number) and, per point, the index of its value.
struct CurveAxis {
  std::string key;
  std::vector<double> values;
  std::vector<int> point_value;
};

/// Theorem 3's certified ultimate bound as reference curves of the metric ultimate_bound (max |x|
/// over the second half; the certificate bounds limsup |x|, the same Euclidean norm) against each
/// swept noise scale, signals.w_scale or signals.delta_scale: one curve "Theorem 3 certificate
/// (<name>)" per delayed-hosmc controller whose design certify() accepts (flags theorem3 and
/// gains) with the controller's chi. The design: the one the controller's `design` file supplied
/// (ControllerSpec::design, when every point has the same), else K, P with ρ = decay_rate
/// (certify's homogeneous default). Δ: the design's Delta if ≥ the measured sup |d|, else the
/// measured one. sup |w|, sup |δ|, sup |d| (Euclidean, at every time the simulator evaluates them:
/// stage_times) are measured by replaying the signal generator of each point for its first
/// min(seeds, 8) run seeds, exactly as the runs draw them; a curve's value at a grid value is the
/// largest bound over the points with that value. One certify() per controller. Lines explaining
/// why a controller or key has no curve go to `notes`. Reads no runs and writes nothing.
std::vector<ReferenceCurve> certificate_curves(const std::vector<SweepPoint>& points, int seeds,
                                               const std::vector<CurveAxis>& axes,
                                               std::vector<std::string>* notes = nullptr);

/// The numeric ISS certificate's bound max |x| on {V ≤ r*} (numeric_certificate's x_norm_max, the
/// same Euclidean norm as ultimate_bound) as reference curves against each swept noise scale
/// (signals.w_scale or signals.delta_scale): one curve "numeric certificate (<name>)" per hosmc
/// (with its v_min) or delayed-hosmc (chi, eta) controller that the grid leaves unchanged, on the
/// chain plant with no actuator limit, sensor, reference, observer, v_max, u_max or psi_min (the
/// certificate's loop). The sups per component, max |w_i|, max |δ_i| and max |d|, are measured per
/// point as certificate_curves measures its Euclidean ones (the values the runs use); a curve's
/// value at a grid value is the largest bound over the points with that value, and a grid value
/// with an uncertified point has none (a note says why). One numeric_certificate() per point and
/// controller: seconds each, so `dhosmc sweep` computes these only with --numeric-certificate.
/// `analysis` picks the level sets: V_P (kDesign) or an optimized W = V_{P_a} (kOptimized, minutes
/// per point; its curve is titled "numeric certificate, W (<name>)").
std::vector<ReferenceCurve> numeric_certificate_curves(
    const std::vector<SweepPoint>& points, int seeds, const std::vector<CurveAxis>& axes,
    std::vector<std::string>* notes = nullptr, AnalysisNorm analysis = AnalysisNorm::kDesign);

}  // namespace dhosmc

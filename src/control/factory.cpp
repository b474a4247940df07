#include "dhosmc/control/factory.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "dhosmc/control/baselines.hpp"
#include "dhosmc/control/classics.hpp"
#include "dhosmc/control/delayed_hosmc.hpp"
#include "dhosmc/control/hosmc.hpp"
#include "dhosmc/control/output_feedback.hpp"
#include "dhosmc/error.hpp"

namespace dhosmc {

const std::vector<std::string>& controller_kinds() {
  static const std::vector<std::string> kinds = [] {
    std::vector<std::string> v;
    for (const ControllerKind k : kControllerKinds) v.emplace_back(to_string(k));
    return v;
  }();
  return kinds;
}

namespace {

std::unique_ptr<Controller> make_state_feedback(const ControllerSpec& s, double step, int n);

}  // namespace

std::unique_ptr<Controller> make_controller(const ControllerSpec& s, double step, int n) {
  if (s.observer.kind == ObserverKind::kNone) return make_state_feedback(s, step, n);
  if (!accepts_observer(s.kind))
    raise_error(InputError("observer does not apply to kind " + std::string(to_string(s.kind)) +
                           ": its sliding variable σ = cᵀy is a measured output"));
  auto inner = make_state_feedback(s, step, n);
  LevantParams p;
  p.order = s.observer.order == 0 ? inner->order() - 1 : s.observer.order;
  p.L = s.observer.L;
  p.discretization = s.observer.discretization;
  p.lambda = s.observer.lambda;
#if DHOSMC_EXCEPTIONS
  try {
    return std::make_unique<OutputFeedback>(std::move(inner), p, step);
  } catch (const InputError& e) {
    throw InputError(std::string("observer.") + e.what());
  }
#else  // the handler receives the differentiator's own message, without "observer."
  return std::make_unique<OutputFeedback>(std::move(inner), p, step);
#endif
}

namespace {

// What the two ILF laws (Theorems 1 and 2) take alike: K, P and how u = K D_r(λ⁻¹) y is formed.
template <class Params>
Params ilf_params(const ControllerSpec& s, double step) {
  Params p;
  p.gains = {s.K, s.P};
  p.norm = s.norm;
  p.discretization = s.discretization;
  p.u_max = s.u_max;
  p.on_nonfinite = s.on_nonfinite;
  p.step = step;
  return p;
}

std::unique_ptr<Controller> make_state_feedback(const ControllerSpec& s, double step, int n) {
  const std::string kind(to_string(s.kind));
  switch (s.kind) {
    case ControllerKind::kHosmc:
    case ControllerKind::kDelayedHosmc: {
      if (s.P.size() == 0) raise_error(InputError("P is required for kind " + kind));
      if (s.K.size() == 0) raise_error(InputError("K is required for kind " + kind));
      if (s.kind == ControllerKind::kHosmc) {
        auto p = ilf_params<HosmcParams>(s, step);
        p.v_min = s.v_min;
        p.v_max = s.v_max;
        return std::make_unique<Hosmc>(p);
      }
      auto p = ilf_params<DelayedHosmcParams>(s, step);
      p.chi = s.chi;
      p.eta = s.eta;
      p.psi_min = s.psi_min;
      return std::make_unique<DelayedHosmc>(p);
    }
    case ControllerKind::kLinear:
      if (s.K.size() == 0) raise_error(InputError("K is required for kind linear"));
      return std::make_unique<LinearFeedback>(s.K);
    case ControllerKind::kSmc:
      if (s.c.size() == 0) raise_error(InputError("c is required for kind smc"));
      return std::make_unique<FirstOrderSmc>(s.k, s.c);
    case ControllerKind::kSuperTwisting:
      if (s.c.size() == 0) raise_error(InputError("c is required for kind super-twisting"));
      return std::make_unique<SuperTwisting>(
          SuperTwistingParams{.c = s.c, .L = s.L, .k1 = s.k1, .k2 = s.k2, .step = step});
    case ControllerKind::kTwisting:
      if (n != 0 && n != 2)
        raise_error(InputError("kind twisting needs plant.order = 2, got " + std::to_string(n)));
      return std::make_unique<Twisting>(TwistingParams{.r1 = s.r1, .r2 = s.r2});
    case ControllerKind::kQuasiContinuous: {
      if (!(s.alpha > 0.0))
        raise_error(InputError("alpha (> 0) is required for kind quasi-continuous"));
      const int r = n != 0 ? n : static_cast<int>(s.betas.size()) + 1;
      if (r > 5)
        raise_error(InputError("kind quasi-continuous needs plant.order (= r) in 1..5, got " +
                               std::to_string(r)));
      return std::make_unique<QuasiContinuous>(
          QuasiContinuousParams{.r = r, .alpha = s.alpha, .betas = s.betas});
    }
  }
  raise_error(
      InputError("kind " + std::to_string(static_cast<int>(s.kind)) + " is not a controller kind"));
}

}  // namespace

namespace {

const ControllerParameter& pseudo_parameter(const std::string& key) {
  static const ControllerParameter step = [] {
    ControllerParameter p;
    p.key = "step";
    p.doc = "sampling step h";
    return p;
  }();
  static const ControllerParameter order = [] {
    ControllerParameter p;
    p.key = "n";
    p.type = ParameterType::kInteger;
    p.lo = 1;
    p.hi = kMaxOrder;
    p.doc = "plant order";
    return p;
  }();
  return key == "step" ? step : order;
}

}  // namespace

ControllerBuilder::ControllerBuilder(const std::string& kind) : kind_(kind) {
  spec_.kind = controller_kind(kind);
  spec_.name = kind;
}

const ControllerParameter& ControllerBuilder::parameter(const std::string& key) const {
  if (key == "step" || key == "n") return pseudo_parameter(key);
  const ControllerParameter* p = find_controller_parameter(key);
  if (p == nullptr || key == "kind") {
    std::vector<std::string> names{"step", "n", "observer"};
    for (const auto& q : controller_parameters())
      if (q.key != "kind") names.push_back(q.key);
    const std::string near = nearest_name(key, names);
    raise_error(InputError("unknown controller parameter \"" + key + "\"" +
                           (near.empty() ? "" : " (did you mean \"" + near + "\"?)")));
  }
  if (const std::string why = not_applicable(spec_.kind, key); !why.empty())
    raise_error(InputError(why));
  return *p;
}

void ControllerBuilder::set(const std::string& key, const ParameterValue& value) {
  const ControllerParameter& p = parameter(key);
  if (key == "step") {
    step_ = checked_number(std::get<double>(value), "step");
    return;
  }
  if (key == "n") {
    n_ = static_cast<int>(checked_integer(std::get<std::int64_t>(value), "n", 1, kMaxOrder));
    return;
  }
  if (p.type == ParameterType::kDesign)
    raise_error(InputError(key + ": a design is applied by the front-end"));
  set_parameter(spec_, key, value);
  given(key);
}

std::unique_ptr<Controller> ControllerBuilder::build() const {
  auto has = [&](const char* k) {
    return std::find(given_.begin(), given_.end(), k) != given_.end();
  };
  if (has("design") && (has("K") || has("P")))
    raise_error(InputError("design and K/P are exclusive: the design supplies K and P"));
  if (const std::string m = missing_parameter(spec_.kind, given_); !m.empty())
    raise_error(InputError(m));
#if DHOSMC_EXCEPTIONS
  try {
    return make_controller(spec_, step_, n_);
  } catch (const InputError& e) {
    throw InputError(kind_ + ": " + e.what());
  }
#else
  return make_controller(spec_, step_, n_);
#endif
}

}  // namespace dhosmc

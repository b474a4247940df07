#include "dhosmc/control/factory.hpp"

#include <stdexcept>
#include <string>

#include "dhosmc/control/baselines.hpp"
#include "dhosmc/control/classics.hpp"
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

std::unique_ptr<Controller> make_state_feedback(const ControllerSpec& s, double step, int n) {
  const std::string kind(to_string(s.kind));
  switch (s.kind) {
    case ControllerKind::kHosmc:
    case ControllerKind::kDelayedHosmc: {
      if (s.P.size() == 0) raise_error(InputError("P is required for kind " + kind));
      if (s.K.size() == 0) raise_error(InputError("K is required for kind " + kind));
      const IlfDiscretization disc = s.discretization;
      if (s.kind == ControllerKind::kHosmc)
        return std::make_unique<Hosmc>(
            HosmcParams{{s.K, s.P}, s.v_min, s.v_max, s.norm, disc, step});
      return std::make_unique<DelayedHosmc>(
          DelayedHosmcParams{{s.K, s.P}, s.chi, s.eta, step, s.norm, disc});
    }
    case ControllerKind::kLinear:
      if (s.K.size() == 0) raise_error(InputError("K is required for kind linear"));
      return std::make_unique<LinearFeedback>(s.K);
    case ControllerKind::kSmc:
      if (s.c.size() == 0) raise_error(InputError("c is required for kind smc"));
      return std::make_unique<FirstOrderSmc>(s.k, s.c);
    case ControllerKind::kSuperTwisting:
      if (s.c.size() == 0) raise_error(InputError("c is required for kind super-twisting"));
      return std::make_unique<SuperTwisting>(SuperTwistingParams{s.c, s.L, s.k1, s.k2, step});
    case ControllerKind::kTwisting:
      if (n != 0 && n != 2)
        raise_error(InputError("kind twisting needs plant.order = 2, got " + std::to_string(n)));
      return std::make_unique<Twisting>(TwistingParams{s.r1, s.r2});
    case ControllerKind::kQuasiContinuous: {
      if (!(s.alpha > 0.0))
        raise_error(InputError("alpha (> 0) is required for kind quasi-continuous"));
      const int r = n != 0 ? n : static_cast<int>(s.betas.size()) + 1;
      if (r > 5)
        raise_error(InputError("kind quasi-continuous needs plant.order (= r) in 1..5, got " +
                               std::to_string(r)));
      return std::make_unique<QuasiContinuous>(QuasiContinuousParams{r, s.alpha, s.betas});
    }
  }
  raise_error(
      InputError("kind " + std::to_string(static_cast<int>(s.kind)) + " is not a controller kind"));
}

}  // namespace

}  // namespace dhosmc

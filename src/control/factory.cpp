#include "dhosmc/control/factory.hpp"

#include <stdexcept>

#include "dhosmc/control/baselines.hpp"
#include "dhosmc/control/hosmc.hpp"

namespace dhosmc {

const std::vector<std::string>& controller_kinds() {
  static const std::vector<std::string> kinds{"hosmc", "delayed-hosmc", "linear", "smc"};
  return kinds;
}

std::unique_ptr<Controller> make_controller(const ControllerSpec& s, double step) {
  if (s.kind == "hosmc" || s.kind == "delayed-hosmc") {
    if (s.P.size() == 0) throw std::invalid_argument("P is required for kind " + s.kind);
    if (s.K.size() == 0) throw std::invalid_argument("K is required for kind " + s.kind);
    if (s.kind == "hosmc") return std::make_unique<Hosmc>(HosmcParams{{s.K, s.P}, s.v_min, s.v_max, s.norm});
    return std::make_unique<DelayedHosmc>(DelayedHosmcParams{{s.K, s.P}, s.chi, s.eta, step, s.norm});
  }
  if (s.kind == "linear") {
    if (s.K.size() == 0) throw std::invalid_argument("K is required for kind linear");
    return std::make_unique<LinearFeedback>(s.K);
  }
  if (s.kind == "smc") {
    if (s.c.size() == 0) throw std::invalid_argument("c is required for kind smc");
    return std::make_unique<FirstOrderSmc>(s.k, s.c);
  }
  throw std::invalid_argument("kind \"" + s.kind + "\" is not a controller kind");
}

}  // namespace dhosmc

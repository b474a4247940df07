// dhosmc/model: the homogeneous norm V(y) of eq. (Q) and the matrices of the chain of integrators.
#include <string>

#include "bindings.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"
#include "dhosmc/model/chain.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"

namespace dhosmc::python {
namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

NormOptions norm_options(const std::string& method, double tolerance, int max_steps) {
  NormOptions o;
  if (method == "newton")
    o.method = NormMethod::kNewton;
  else if (method == "bisection")
    o.method = NormMethod::kBisection;
  else
    throw InputError("method must be \"newton\" or \"bisection\", got \"" + method + "\"");
  // The scenario reader's ranges (bisection_tolerance, bisection_max_steps).
  o.bisection_tolerance =
      checked_number(tolerance, "bisection_tolerance", NumberRange::non_negative());
  o.bisection_max_steps =
      static_cast<int>(checked_integer(max_steps, "bisection_max_steps", 0, 10000));
  return o;
}

void check_width(const HomogeneousNorm& V, py::ssize_t got) {
  if (got != V.order())
    throw InputError("y has " + std::to_string(got) + " entries per point, expected " +
                     std::to_string(V.order()) + " (the order of P)");
}

/// V of one point (1-D y: a float) or of each row of an (m, n) array (an array of m values).
py::object evaluate(const HomogeneousNorm& V, const Array& y, double guess) {
  if (y.ndim() == 1) {
    check_width(V, y.shape(0));
    return py::float_(V.evaluate(Eigen::Map<const Vector>(y.data(), V.order()), guess));
  }
  if (y.ndim() != 2) throw InputError("y must be a vector (n,) or an array of rows (m, n)");
  check_width(V, y.shape(1));
  const py::ssize_t rows = y.shape(0);
  std::vector<double> out(static_cast<std::size_t>(rows));
  {
    py::gil_scoped_release release;
    V.evaluate_rows(y.data(), static_cast<std::size_t>(rows), out.data(), guess);
  }
  return to_numpy(std::move(out), {rows});
}

}  // namespace

void bind_model(py::module_& m) {
  using namespace pybind11::literals;
  m.attr("MAX_ORDER") = kMaxOrder;
  m.def("shift_matrix", &shift_matrix, "n"_a, "A of eq. (LS): ones on the first superdiagonal.");
  m.def("input_vector", &input_vector, "n"_a, "b = e_n.");
  m.def("dilation_generator", &dilation_generator, "n"_a, "G_r = diag(n, ..., 1).");
  m.def("dilation", &dilation, "n"_a, "lam"_a, "D_r(lam) = diag(lam^n, ..., lam).");

  py::class_<HomogeneousNorm>(m, "HomogeneousNorm",
                              "The implicit Lyapunov function V(y) of eq. (Q): "
                              "y' D_r(1/V) P D_r(1/V) y = 1.")
      .def(
          py::init([](const Matrix& P, const std::string& method, double tolerance, int max_steps) {
            return HomogeneousNorm(P, norm_options(method, tolerance, max_steps));
          }),
          "P"_a, py::kw_only(), "method"_a = "newton", "bisection_tolerance"_a = 1e-6,
          "bisection_max_steps"_a = 20)
      .def(
          "__call__", [](const HomogeneousNorm& V, const Array& y) { return evaluate(V, y, 0.0); },
          "y"_a, "V(y) for y of shape (n,) (a float) or of each row of y of shape (m, n).")
      .def("evaluate", &evaluate, "y"_a, "guess"_a = 0.0,
           "V(y) starting from a guess (e.g. the previous V); guess <= 0: cold start.")
      .def(
          "Q",
          [](const HomogeneousNorm& V, double v, const Array& y) {
            if (y.ndim() != 1) throw InputError("y must be a vector (n,)");
            check_width(V, y.shape(0));
            return V.Q(v, Eigen::Map<const Vector>(y.data(), V.order()));
          },
          "V"_a, "y"_a, "Q(V, y) of eq. (Q).")
      .def_property_readonly("order", &HomogeneousNorm::order)
      .def_property_readonly("P", [](const HomogeneousNorm& V) { return Matrix(V.P()); })
      .def_property_readonly("lambda_min", &HomogeneousNorm::lambda_min)
      .def_property_readonly("lambda_max", &HomogeneousNorm::lambda_max)
      .def("__repr__", [](const HomogeneousNorm& V) {
        return "<dhosmc.HomogeneousNorm of order " + std::to_string(V.order()) + ">";
      });
}

}  // namespace dhosmc::python

// The Python module dhosmc._core: one bind_* function per folder of include/dhosmc/ (each in the
// .cpp of the same name), called in order from module.cpp. Adding a component is one line there.
#pragma once

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "dhosmc/io/design_file.hpp"

namespace dhosmc::python {

namespace py = pybind11;

void bind_errors(py::module_& m);   // module.cpp: InputError, NumericalError
void bind_model(py::module_& m);    // model.cpp: HomogeneousNorm, chain matrices
void bind_design(py::module_& m);   // design.cpp: designs, certificate, design files
void bind_control(py::module_& m);  // control.cpp: controllers
void bind_sim(py::module_& m);      // sim.cpp: simulate
void bind_tune(py::module_& m);     // tune.cpp: tune (io/tune_run.hpp)

/// The Python exception type dhosmc.NumericalError (set by bind_errors).
py::object numerical_error_type();

/// A numpy array that owns `data` (moved, not copied) through a capsule.
template <class T>
py::array_t<T> to_numpy(std::vector<T>&& data, std::vector<py::ssize_t> shape) {
  auto* owner = new std::vector<T>(std::move(data));
  py::capsule capsule(owner, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(std::move(shape), owner->data(), capsule);
}

/// JSON text → Python object (json.loads).
py::object from_json(const std::string& text);

/// A Design as a dict: the keys of the design JSON file, with K, P, X, Y as numpy arrays.
py::dict design_to_dict(const Design& d);
/// A design from a dict (as returned by the design functions) or the path of a design file;
/// validated like a design file (InputError naming `source`).
Design design_from_object(const py::handle& obj, int expected_order = -1);

}  // namespace dhosmc::python

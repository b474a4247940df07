// dhosmc._core: the compiled part of the Python package dhosmc (python/dhosmc/__init__.py).
#include <stdexcept>

#include "bindings.hpp"
#include "dhosmc/error.hpp"

namespace dhosmc::python {
namespace {

py::object& numerical_error_storage() {
  static py::object type;  // leaked on purpose: lives as long as the interpreter
  return type;
}

}  // namespace

py::object numerical_error_type() {
  return numerical_error_storage();
}

py::object from_json(const std::string& text) {
  return py::module_::import("json").attr("loads")(text);
}

void bind_errors(py::module_& m) {
  // InputError is a ValueError, NumericalError a RuntimeError; the messages are the CLI's.
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  static py::exception<NumericalError> numerical_error(m, "NumericalError", PyExc_RuntimeError);
  static py::exception<IoError> io_error(m, "IoError", PyExc_OSError);
  numerical_error_storage() = numerical_error;
  input_error.doc() = "Bad input (the CLI's exit code 2); a ValueError.";
  numerical_error.doc() = "A numerical failure (the CLI's exit code 3); a RuntimeError.";
  io_error.doc() = "A failed write (no space, an I/O error; the CLI's exit code 4); an OSError.";
  // dhosmc::Error's three kinds; anything else is a bug (pybind11's RuntimeError).
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(input_error.ptr(), e.what());
    } catch (const NumericalError& e) {
      PyErr_SetString(numerical_error.ptr(), e.what());
    } catch (const IoError& e) {
      PyErr_SetString(io_error.ptr(), e.what());
    }
  });
}

}  // namespace dhosmc::python

PYBIND11_MODULE(_core, m) {
  using namespace dhosmc::python;
  m.doc() = "dhosmc: delayed higher-order sliding mode control (compiled core)";
  bind_errors(m);
  bind_model(m);
  bind_design(m);
  bind_control(m);
  bind_sim(m);
  bind_tune(m);
}

// The two kinds of failure dhosmc reports (the CLI maps them to exit codes 2 and 3).
#pragma once

#include <stdexcept>
#include <string>

namespace dhosmc {

/// Bad user input: the message names the key or argument and the problem. CLI exit code 2.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A numerical failure (divergence, NaN, infeasible or inaccurate LMI). CLI exit code 3.
struct NumericalError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace dhosmc

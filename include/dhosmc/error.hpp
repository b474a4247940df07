// The kinds of failure dhosmc reports (the CLI maps them to exit codes 2, 3 and 4).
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

/// The operating system failed a write, flush, sync or rename of an output (no space left, quota,
/// I/O error, file too large, permission lost mid-run): the message names the file and the
/// system's reason. Nothing partial is left in the output's place. CLI exit code 4.
struct IoError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace dhosmc

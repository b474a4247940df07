// The kinds of failure dhosmc reports (the CLI maps them to exit codes 2, 3 and 4).
#pragma once

#include <stdexcept>
#include <string>

namespace dhosmc {

/// Every failure dhosmc reports: front-ends (the CLI, Python, Octave) catch these and only these;
/// anything else escaping is a bug ("internal error").
struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Bad user input: the message names the key or argument and the problem. CLI exit code 2.
/// Thrown by every layer, the core's constructors included (a parameter out of its range).
struct InputError : Error {
  using Error::Error;
};

/// A numerical failure (divergence, NaN, infeasible or inaccurate LMI). CLI exit code 3.
struct NumericalError : Error {
  using Error::Error;
};

/// The operating system failed a write, flush, sync or rename of an output (no space left, quota,
/// I/O error, file too large, permission lost mid-run): the message names the file and the
/// system's reason. Nothing partial is left in the output's place. CLI exit code 4.
struct IoError : Error {
  using Error::Error;
};

}  // namespace dhosmc

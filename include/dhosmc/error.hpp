// The kinds of failure dhosmc reports (the CLI maps them to exit codes 2, 3 and 4).
#pragma once

#include <stdexcept>
#include <string>
#include <type_traits>

// Whether this translation unit is compiled with exceptions (GCC and Clang define both macros).
#if defined(__cpp_exceptions) || defined(__EXCEPTIONS)
#define DHOSMC_EXCEPTIONS 1
#else
#define DHOSMC_EXCEPTIONS 0
#endif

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

/// Called with the failure's kind ("InputError", "NumericalError") and message when dhosmc::core
/// is built without exceptions (-fno-exceptions: DHOSMC_NO_EXCEPTIONS, docs/embedded.md); the
/// program then aborts. The default handler prints "dhosmc: <kind>: <message>" to stderr.
using ErrorHandler = void (*)(const char* kind, const char* message);
/// Sets the handler (nullptr: the default); returns the previous one.
ErrorHandler set_error_handler(ErrorHandler handler);

namespace detail {
[[noreturn]] void fail(const char* kind, const char* message);
template <class E>
constexpr const char* error_kind() {
  if constexpr (std::is_same_v<E, NumericalError>)
    return "NumericalError";
  else if constexpr (std::is_same_v<E, IoError>)
    return "IoError";
  else
    return "InputError";
}
}  // namespace detail

/// Reports `error`: throws it, or without exceptions hands it to the error handler and aborts.
/// The core raises this way only while validating parameters, never on a hot path.
template <class E>
[[noreturn]] void raise_error(const E& error) {
#if DHOSMC_EXCEPTIONS
  throw error;
#else
  detail::fail(detail::error_kind<E>(), error.what());
#endif
}

}  // namespace dhosmc

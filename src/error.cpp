// The error handler of dhosmc::core built without exceptions (include/dhosmc/error.hpp).
#include "dhosmc/error.hpp"

#include <atomic>
#include <cstdio>
#include <cstdlib>

namespace dhosmc {
namespace {

void print_error(const char* kind, const char* message) {
  std::fprintf(stderr, "dhosmc: %s: %s\n", kind, message);
}

std::atomic<ErrorHandler> handler{&print_error};

}  // namespace

ErrorHandler set_error_handler(ErrorHandler h) {
  return handler.exchange(h ? h : &print_error);
}

namespace detail {

void fail(const char* kind, const char* message) {
  handler.load()(kind, message);
  std::abort();
}

}  // namespace detail
}  // namespace dhosmc

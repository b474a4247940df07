// The checks every reader applies to what it reads (scenario TOML, design JSON, the CLI's options,
// the Python module's arguments), so that no number or file reaches the computations unchecked.
// docs/limits.md lists the bounds.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace dhosmc {

/// The largest magnitude of any number read: products of two inputs (P y, zᵀPz, ξ^χ, …) stay
/// finite in double, so a computation on in-range input never overflows to inf or NaN.
inline constexpr double kMaxInputMagnitude = 1e150;

/// An interval of admissible values; the ends default to ±kMaxInputMagnitude.
struct NumberRange {
  double lo = -kMaxInputMagnitude, hi = kMaxInputMagnitude;
  bool lo_open = false, hi_open = false;  ///< whether lo, hi themselves are excluded
  bool allow_inf = false;                 ///< +inf is accepted too (v_max: no upper limit)

  static NumberRange any() { return {}; }
  static NumberRange positive() { return {0.0, kMaxInputMagnitude, true}; }       // (0, M]
  static NumberRange non_negative() { return {0.0, kMaxInputMagnitude, false}; }  // [0, M]
  static NumberRange above(double lo) { return {lo, kMaxInputMagnitude, true}; }  // (lo, M]
};

/// "a finite number > 0 and <= 1e150", …: the range as the messages show it.
std::string describe(const NumberRange& range);

/// printf's "%.6g" of v: the numbers of messages and summaries.
std::string format_g6(double v);

/// "an integer >= 1 and <= 20" (no upper end shown for INT64_MAX).
std::string integer_range(std::int64_t lo, std::int64_t hi);

/// v if it is finite (or +inf where allowed) and in `range`; else InputError
/// "<key> must be a finite number > 0 and <= 1e150, got inf".
double checked_number(double v, const std::string& key, const NumberRange& range = {});

/// v if lo ≤ v ≤ hi; else InputError "<key> must be an integer >= lo and <= hi, got v". Check
/// before narrowing: the caller passes the value as read (int64), never a value already cast to
/// int.
std::int64_t checked_integer(std::int64_t v, const std::string& key, std::int64_t lo,
                             std::int64_t hi);

/// The same for an integer given as text (CLI options): InputError if it is not an integer or out
/// of lo..hi (no wrapping: "4294967299" is out of range, not 3).
std::int64_t parse_integer(const std::string& text, const std::string& key, std::int64_t lo,
                           std::int64_t hi);

/// The same for a number given as text (CLI options, --x0 entries): InputError if it is not a
/// number or fails checked_number.
double parse_number(const std::string& text, const std::string& key, const NumberRange& range = {});

/// The candidate nearest to `word` by edit distance, or "" if none is reasonably close (the "did
/// you mean" of the messages).
std::string nearest_name(const std::string& word, const std::vector<std::string>& candidates);

/// `s` without its leading and trailing blanks (spaces and tabs: what --set, --grid and the
/// signals' let definitions may pad a key or a value with).
std::string trim(const std::string& s);

/// The shortest text that reads back as v, "e+150" shown as "e150": how messages show numbers.
std::string shortest_number(double v);

}  // namespace dhosmc

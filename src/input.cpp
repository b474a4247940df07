#include "dhosmc/input.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "dhosmc/error.hpp"

namespace dhosmc {

std::string shortest_number(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, r.ptr);
  if (const auto e = s.find("e+"); e != std::string::npos) s.erase(e + 1, 1);
  return s;
}

namespace {

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

}  // namespace

std::string nearest_name(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_d) best_d = d, best = c;
  }
  const std::size_t limit = std::max<std::size_t>(2, word.size() / 3);
  return best_d <= limit && best_d < word.size() ? best : "";
}

std::string describe(const NumberRange& r) {
  std::string s = "a finite number ";
  if (r.lo == -kMaxInputMagnitude && r.hi == kMaxInputMagnitude && !r.lo_open && !r.hi_open)
    s += "of magnitude <= " + shortest_number(kMaxInputMagnitude);
  else
    s += (r.lo_open ? "> " : ">= ") + shortest_number(r.lo) + " and " + (r.hi_open ? "< " : "<= ") +
         shortest_number(r.hi);
  return r.allow_inf ? s + ", or inf" : s;
}

double checked_number(double v, const std::string& key, const NumberRange& r) {
  if (r.allow_inf && v == std::numeric_limits<double>::infinity()) return v;
  const bool above_lo = r.lo_open ? v > r.lo : v >= r.lo;
  const bool below_hi = r.hi_open ? v < r.hi : v <= r.hi;
  if (!std::isfinite(v) || !above_lo || !below_hi)
    raise_error(InputError(key + " must be " + describe(r) + ", got " + shortest_number(v)));
  return v;
}

std::string integer_range(std::int64_t lo, std::int64_t hi) {
  std::string s = "an integer >= " + std::to_string(lo);
  if (hi != std::numeric_limits<std::int64_t>::max()) s += " and <= " + std::to_string(hi);
  return s;
}

std::int64_t checked_integer(std::int64_t v, const std::string& key, std::int64_t lo,
                             std::int64_t hi) {
  if (v < lo || v > hi)
    raise_error(
        InputError(key + " must be " + integer_range(lo, hi) + ", got " + std::to_string(v)));
  return v;
}

std::int64_t parse_integer(const std::string& text, const std::string& key, std::int64_t lo,
                           std::int64_t hi) {
  std::int64_t v = 0;
  const char* b = text.data();
  const char* e = b + text.size();
  if (b != e && *b == '+') ++b;
  const auto r = std::from_chars(b, e, v);
  const std::string range = integer_range(lo, hi);
  if (r.ec == std::errc::result_out_of_range && r.ptr == e)
    raise_error(InputError(key + " must be " + range + ", got " + text));
  if (r.ec != std::errc() || r.ptr != e || text.empty())
    raise_error(InputError(key + " must be " + range + ", got \"" + text + "\""));
  return checked_integer(v, key, lo, hi);
}

double parse_number(const std::string& text, const std::string& key, const NumberRange& range) {
  double v = 0;
  const char* b = text.data();
  const char* e = b + text.size();
  while (b != e && *b == ' ') ++b;
  if (b != e && *b == '+') ++b;
  const auto r = std::from_chars(b, e, v);
  // from_chars leaves v unset when out of range: show the text, it is what was given.
  if (r.ec == std::errc::result_out_of_range && r.ptr == e)
    raise_error(InputError(key + " must be " + describe(range) + ", got " + text));
  if (r.ec != std::errc() || r.ptr != e)
    raise_error(InputError(key + ": \"" + text + "\" is not a number"));
  return checked_number(v, key, range);
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

std::string format_g6(double v) {
  char s[32];
  std::snprintf(s, sizeof s, "%.6g", v);
  return s;
}

}  // namespace dhosmc

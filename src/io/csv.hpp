// Fields and numbers as the sweep's text files hold them (runs.csv, the figures' data), and as
// they are read back: one place, so that what is written round-trips.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace dhosmc::csv {

/// A field: quoted when it holds a comma, a quote or a line break.
std::string field(const std::string& s);
/// The fields of one line ("" inside quotes is one ").
std::vector<std::string> split(const std::string& line);
/// v with 17 significant digits (as %.17g): it reads back exactly.
std::string number_text(double v);
/// Whether `s` is a number (what the tables hold, or anything else strtod reads whole: a leading
/// +, hex, out of range); v receives it.
bool read_number(const std::string& s, double& v);
/// Whether `s` is a decimal integer, whole; v receives it.
bool read_integer(const std::string& s, std::int64_t& v);

}  // namespace dhosmc::csv

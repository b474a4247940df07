#include "csv.hpp"

#include <charconv>
#include <cstdlib>

namespace dhosmc::csv {

std::string field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size();) {  // whole runs of plain characters at a time
    if (!quoted) {
      const std::size_t j = line.find_first_of(",\"", i);
      out.back().append(line, i, (j == std::string::npos ? line.size() : j) - i);
      if (j == std::string::npos) break;
      if (line[j] == ',') {
        out.emplace_back();
      } else {
        quoted = true;
      }
      i = j + 1;
    } else {
      const std::size_t j = line.find('"', i);
      out.back().append(line, i, (j == std::string::npos ? line.size() : j) - i);
      if (j == std::string::npos) break;
      if (j + 1 < line.size() && line[j + 1] == '"') {  // "" inside quotes: one "
        out.back() += '"';
        i = j + 2;
      } else {
        quoted = false;
        i = j + 1;
      }
    }
  }
  return out;
}

std::string number_text(double v) {
  char buf[32];
  return std::string(buf,
                     std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 17).ptr);
}

bool read_number(const std::string& s, double& v) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);  // what the tables hold
  if (r.ec == std::errc() && r.ptr == s.data() + s.size()) return true;
  const char* b = s.c_str();  // anything else strtod reads (a leading +, hex, out of range)
  char* end = nullptr;
  v = std::strtod(b, &end);
  return !s.empty() && end == b + s.size();
}

bool read_integer(const std::string& s, std::int64_t& v) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

}  // namespace dhosmc::csv

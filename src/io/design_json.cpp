#include "design_json.hpp"

#include <fstream>
#include <nlohmann/json.hpp>

#include "dhosmc/error.hpp"

namespace dhosmc {

DesignGains read_design_json(const std::string& path, int n) {
  const std::string where = "design file \"" + path + "\": ";
  std::ifstream in(path);
  if (!in) throw InputError(where + "cannot be read");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(where + "invalid JSON: " + e.what());
  }
  if (!j.is_object()) throw InputError(where + "expected a JSON object with keys n, K, P");
  for (const char* key : {"n", "K", "P"})
    if (!j.contains(key)) throw InputError(where + "key \"" + key + "\" is missing");
  if (!j["n"].is_number_integer()) throw InputError(where + "\"n\" must be an integer");
  if (j["n"].get<long long>() != n)
    throw InputError(where + "\"n\" is " + j["n"].dump() + ", expected " + std::to_string(n) +
                     " (plant.order)");
  auto row = [&](const nlohmann::json& a, const std::string& key) {
    if (!a.is_array() || static_cast<int>(a.size()) != n)
      throw InputError(where + "\"" + key + "\" must be an array of " + std::to_string(n) +
                       " numbers");
    Vector v(n);
    for (int i = 0; i < n; ++i) {
      if (!a[i].is_number())
        throw InputError(where + "\"" + key + "\"[" + std::to_string(i) + "] must be a number");
      v[i] = a[i].get<double>();
    }
    return v;
  };
  DesignGains g;
  g.K = row(j["K"], "K");
  const auto& P = j["P"];
  if (!P.is_array() || static_cast<int>(P.size()) != n)
    throw InputError(where + "\"P\" must be an array of " + std::to_string(n) + " rows");
  g.P.resize(n, n);
  for (int i = 0; i < n; ++i) g.P.row(i) = row(P[i], "P[" + std::to_string(i) + "]").transpose();
  return g;
}

}  // namespace dhosmc

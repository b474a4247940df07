#include "dhosmc/io/design_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <toml++/toml.h>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "dhosmc/design/plant_transform.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"
#include "dhosmc/io/input_file.hpp"

namespace dhosmc {
namespace {

using nlohmann::json;

json vector_json(const Vector& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

json matrix_json(const Matrix& M) {
  json a = json::array();
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    json row = json::array();
    for (Eigen::Index j = 0; j < M.cols(); ++j) row.push_back(M(i, j));
    a.push_back(row);
  }
  return a;
}

[[noreturn]] void fail(const std::string& source, const std::string& what) {
  throw InputError("design " + source + ": " + what);
}

// Every number of a design is bounded (|x| <= kMaxInputMagnitude), so that P y, zᵀPz and the
// eigenvalues of P, PG + GP cannot overflow: P = 1e308·I is refused here, naming the entry.
double number(const json& v, const std::string& source, const std::string& key) {
  if (!v.is_number()) fail(source, "\"" + key + "\" must be a number");
  try {
    return checked_number(v.get<double>(), "\"" + key + "\"");
  } catch (const InputError& e) {
    fail(source, e.what());
  }
}

// An integer in [lo, hi], checked before narrowing: nlohmann keeps integers as int64 or uint64,
// and get<int>() would wrap 4294967299 to 3.
int integer(const json& v, const std::string& source, const std::string& key, int lo, int hi) {
  if (!v.is_number_integer()) fail(source, "\"" + key + "\" must be an integer");
  try {
    if (v.is_number_unsigned() && v.get<std::uint64_t>() > static_cast<std::uint64_t>(hi))
      throw InputError("\"" + key + "\" must be " + integer_range(lo, hi) + ", got " +
                       std::to_string(v.get<std::uint64_t>()));
    return static_cast<int>(checked_integer(v.get<std::int64_t>(), "\"" + key + "\"", lo, hi));
  } catch (const InputError& e) {
    fail(source, e.what());
  }
}

Vector read_vector(const json& v, int n, const std::string& source, const std::string& key) {
  if (!v.is_array() || static_cast<int>(v.size()) != n)
    fail(source, "\"" + key + "\" must be an array of " + std::to_string(n) + " numbers");
  Vector out(n);
  for (int i = 0; i < n; ++i) out(i) = number(v[i], source, key + "[" + std::to_string(i) + "]");
  return out;
}

Matrix read_matrix(const json& v, int n, const std::string& source, const std::string& key) {
  if (!v.is_array() || static_cast<int>(v.size()) != n)
    fail(source, "\"" + key + "\" must be an array of " + std::to_string(n) + " rows");
  Matrix M(n, n);
  for (int i = 0; i < n; ++i)
    M.row(i) = read_vector(v[i], n, source, key + "[" + std::to_string(i) + "]").transpose();
  return M;
}

void check_symmetric(const Matrix& M, const std::string& source, const std::string& key) {
  const double scale = M.cwiseAbs().maxCoeff();
  if ((M - M.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale)
    fail(source, "\"" + key + "\" is not symmetric");
}

std::optional<double> optional_number(const json& j, const std::string& source,
                                      const std::string& key) {
  if (!j.contains(key)) return std::nullopt;
  return number(j[key], source, key);
}

json design_json(const Design& d) {
  json j;
  j["kind"] = d.kind;
  j["n"] = d.n;
  j["K"] = vector_json(d.K);
  j["P"] = matrix_json(d.P);
  if (d.X) j["X"] = matrix_json(*d.X);
  if (d.Y) j["Y"] = vector_json(*d.Y);
  if (d.T) j["T"] = matrix_json(*d.T);
  if (d.rho) j["rho"] = *d.rho;
  if (d.rho1) j["rho1"] = *d.rho1;
  if (d.rho2) j["rho2"] = *d.rho2;
  if (d.Delta) j["Delta"] = *d.Delta;
  if (d.objective) j["objective"] = *d.objective;
  if (!d.margins.empty()) j["margins"] = d.margins;
  if (d.certificate) j["certificate"] = *d.certificate;
  if (d.solver)
    j["solver"] = {
        {"status", d.solver->status}, {"code", d.solver->code}, {"time_s", d.solver->time_s}};
  // Derived, so only when it exists (P ≻ 0); a design that cannot have one is still written.
  try {
    j["control_bound"] = ilf_control_bound(d.P, d.K);
  } catch (const InputError&) {
  }
  return j;
}

// A TOML value "v = text": the literal syntax of the scenario files and --set.
toml::table parse_literal(const std::string& text, const std::string& key) {
  try {
    return toml::parse(std::string_view("v = " + text), std::string_view(key));
  } catch (const toml::parse_error& e) {
    throw InputError(key + ": not a TOML/JSON array literal: " + std::string(e.description()));
  }
}

double literal_number(const toml::node& n, const std::string& key) {
  if (const auto* i = n.as_integer()) return checked_number(static_cast<double>(i->get()), key);
  if (const auto* f = n.as_floating_point()) return checked_number(f->get(), key);
  throw InputError(key + " must be a number");
}

Vector literal_vector(const toml::node& n, const std::string& key) {
  const toml::array* a = n.as_array();
  if (!a || a->empty()) throw InputError(key + " must be a non-empty array of numbers");
  if (a->size() > static_cast<std::size_t>(kMaxOrder))
    throw InputError(key + " has " + std::to_string(a->size()) + " entries, at most " +
                     std::to_string(kMaxOrder) + " are supported");
  Vector v(static_cast<Eigen::Index>(a->size()));
  for (std::size_t i = 0; i < a->size(); ++i)
    v(static_cast<Eigen::Index>(i)) =
        literal_number(*a->get(i), key + "[" + std::to_string(i) + "]");
  return v;
}

}  // namespace

Matrix parse_matrix_literal(const std::string& text, const std::string& key) {
  const toml::table t = parse_literal(text, key);
  const toml::array* rows = t["v"].as_array();
  if (!rows || rows->empty())
    throw InputError(key + " must be an array of rows, e.g. [[0, 1], [0, -20]]");
  if (rows->size() > static_cast<std::size_t>(kMaxOrder))
    throw InputError(key + " has " + std::to_string(rows->size()) + " rows, at most " +
                     std::to_string(kMaxOrder) + " are supported");
  Matrix M;
  for (std::size_t i = 0; i < rows->size(); ++i) {
    const Vector r = literal_vector(*rows->get(i), key + "[" + std::to_string(i) + "]");
    if (i == 0) M.resize(static_cast<Eigen::Index>(rows->size()), r.size());
    if (r.size() != M.cols())
      throw InputError(key + "[" + std::to_string(i) + "] has " + std::to_string(r.size()) +
                       " entries, row 0 has " + std::to_string(M.cols()));
    M.row(static_cast<Eigen::Index>(i)) = r.transpose();
  }
  return M;
}

Vector parse_vector_literal(const std::string& text, const std::string& key) {
  const toml::table t = parse_literal(text, key);
  return literal_vector(*t.get("v"), key);
}

PlantCoordinates plant_coordinates(const Design& d, const Matrix& A, const Vector& b) {
  PlantCoordinates p;
  p.form = chain_form(A, b);  // checks A, b and refuses with the reason
  if (A.rows() != d.n)
    throw InputError("plant.A has order " + std::to_string(A.rows()) +
                     " but the design has order " + std::to_string(d.n));
  p.A = A;
  p.b = b;
  p.residual = chain_form_residual(p.form, A, b);
  p.K_x = (d.K.transpose() * p.form.T).transpose();
  p.P_x = p.form.T.transpose() * d.P * p.form.T;
  p.v_bound = ilf_control_bound(d.P, d.K);
  p.u_bound_ilf = p.v_bound / std::abs(p.form.beta);
  return p;
}

std::string design_to_json_string(const Design& d) {
  return design_json(d).dump(2) + "\n";
}

std::string design_to_json_string(const Design& d, const PlantCoordinates& p) {
  json j = design_json(d);
  j["plant"] = {{"A", matrix_json(p.A)},
                {"b", vector_json(p.b)},
                {"T", matrix_json(p.form.T)},
                {"T_inv", matrix_json(p.form.T_inv)},
                {"a", vector_json(p.form.a)},
                {"beta", p.form.beta},
                {"cond_T", p.form.cond_T},
                {"residual", p.residual},
                {"K_x", vector_json(p.K_x)},
                {"P_x", matrix_json(p.P_x)},
                {"u_bound_ilf", p.u_bound_ilf},
                {"u_formula",
                 "z = T x, u = (v - a^T z)/beta with the chain's v = K D_r(1/V) z, |v| <= "
                 "control_bound: |u| <= u_bound_ilf + |a^T T x|/|beta|"}};
  return j.dump(2) + "\n";
}

Design design_from_json_string(const std::string& text, const std::string& source,
                               int expected_order) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {  // syntax errors, and numbers out of the double range
    fail(source, std::string("malformed JSON: ") + e.what());
  }
  if (!j.is_object()) fail(source, "must be a JSON object");
  for (const char* key : {"kind", "n", "K", "P"})
    if (!j.contains(key)) fail(source, std::string("missing key \"") + key + "\"");
  Design d;
  if (!j["kind"].is_string()) fail(source, "\"kind\" must be a string");
  d.kind = j["kind"].get<std::string>();
  if (d.kind != "homogeneous" && d.kind != "lmi")
    fail(source, "\"kind\" must be \"homogeneous\" or \"lmi\", got \"" + d.kind + "\"");
  d.n = integer(j["n"], source, "n", 1, kMaxOrder);
  if (expected_order >= 0 && d.n != expected_order)
    fail(source, "order n = " + std::to_string(d.n) + " does not match the expected order " +
                     std::to_string(expected_order));
  d.K = read_vector(j["K"], d.n, source, "K");
  d.P = read_matrix(j["P"], d.n, source, "P");
  check_symmetric(d.P, source, "P");
  if (j.contains("X")) {
    d.X = read_matrix(j["X"], d.n, source, "X");
    check_symmetric(*d.X, source, "X");
  }
  if (j.contains("Y")) d.Y = read_vector(j["Y"], d.n, source, "Y");
  if (j.contains("T")) d.T = read_matrix(j["T"], d.n, source, "T");
  d.rho = optional_number(j, source, "rho");
  d.rho1 = optional_number(j, source, "rho1");
  d.rho2 = optional_number(j, source, "rho2");
  d.Delta = optional_number(j, source, "Delta");
  if (j.contains("objective")) {
    if (!j["objective"].is_string()) fail(source, "\"objective\" must be a string");
    d.objective = j["objective"].get<std::string>();
  }
  if (j.contains("certificate")) {
    if (!j["certificate"].is_string()) fail(source, "\"certificate\" must be a string");
    d.certificate = j["certificate"].get<std::string>();
  }
  if (j.contains("margins")) {
    if (!j["margins"].is_object()) fail(source, "\"margins\" must be an object");
    for (const auto& [name, v] : j["margins"].items())
      d.margins[name] = number(v, source, "margins." + name);
  }
  if (j.contains("solver")) {
    const json& s = j["solver"];
    if (!s.is_object()) fail(source, "\"solver\" must be an object");
    SolverInfo info;
    if (s.contains("status")) {
      if (!s["status"].is_string()) fail(source, "\"solver.status\" must be a string");
      info.status = s["status"].get<std::string>();
    }
    if (s.contains("code")) {
      info.code = integer(s["code"], source, "solver.code", std::numeric_limits<int>::min(),
                          std::numeric_limits<int>::max());
    }
    if (s.contains("time_s")) info.time_s = number(s["time_s"], source, "solver.time_s");
    d.solver = info;
  }
  return d;
}

Design read_design_file(const std::string& path, int expected_order) {
  return design_from_json_string(read_input_file(path, "design file \"" + path + "\""),
                                 "file \"" + path + "\"", expected_order);
}

}  // namespace dhosmc

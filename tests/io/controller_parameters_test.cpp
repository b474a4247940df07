// The controller table (dhosmc/control/controller_parameters.hpp) through the TOML reader: every
// case generated from it, the key lists of the messages, and the README's reference.
#include "dhosmc/control/controller_parameters.hpp"

#include <gtest/gtest.h>

#include <charconv>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "../io/test_util.hpp"
#include "dhosmc/control/factory.hpp"
#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/io/design_file.hpp"
#include "dhosmc/io/scenario_file.hpp"

namespace dhosmc {
namespace {

std::string join_for_test(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& k : v) s += (s.empty() ? "" : " ") + k;
  return s;
}

std::string toml_text(const ParameterValue& v) {
  struct {
    std::string operator()(double x) const {
      char buf[32];
      const auto r = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, 17);
      return std::string(buf, r.ptr);
    }
    std::string operator()(std::int64_t x) const { return std::to_string(x); }
    std::string operator()(const std::string& s) const { return "\"" + s + "\""; }
    std::string operator()(const Vector& x) const {
      std::string s = "[";
      for (Eigen::Index i = 0; i < x.size(); ++i) s += (i ? ", " : "") + (*this)(x[i]);
      return s + "]";
    }
    std::string operator()(const Matrix& m) const {
      std::string s = "[";
      for (Eigen::Index i = 0; i < m.rows(); ++i)
        s += (i ? ", " : "") + (*this)(Vector(m.row(i).transpose()));
      return s + "]";
    }
  } text;
  return std::visit(text, v);
}

// A scenario of plant order kCaseOrder and step kCaseStep holding the case's one controller.
std::string case_toml(const ParameterCase& c) {
  std::string top, observer;
  for (const auto& [key, value] : c.params) {
    if (key.rfind("observer.", 0) == 0)
      observer += key.substr(9) + " = " + toml_text(value) + "\n";
    else
      top += key + " = " + toml_text(value) + "\n";
  }
  return "[plant]\norder = " + std::to_string(kCaseOrder) +
         "\nx0 = [0.1, 0.2]\n[simulation]\nstep = " + toml_text(kCaseStep) +
         "\nduration = 0.05\n[[controller]]\nkind = \"" + c.kind + "\"\n" + top +
         (observer.empty() ? "" : "[controller.observer]\n" + observer);
}

TEST(ControllerParameters, EveryCaseThroughToml) {
  const auto dir = testing::fresh_dir("controller_parameters");
  testing::write_file(dir / "design.json",
                      design_to_json_string(to_design(design_homogeneous(kCaseOrder, 2.0))));
  const auto cases = controller_parameter_cases();
  std::size_t accepted = 0;
  for (const ParameterCase& c : cases) {
    const std::string text = case_toml(c);
    std::string error;
    try {
      read_scenario_text(text, (dir / "scenario.toml").string(), {});
    } catch (const InputError& e) {
      error = e.what();
    }
    if (c.error.empty()) {
      EXPECT_EQ(error, "") << c.name << "\n" << text;
      ++accepted;
    } else {
      EXPECT_NE(error.find(c.error), std::string::npos)
          << c.name << ": expected \"" << c.error << "\", got \"" << error << "\"\n"
          << text;
    }
  }
  // Every key of every kind has its valid case.
  std::size_t applicable = 0;
  for (const auto& p : controller_parameters())
    if (p.key != "kind") applicable += p.kinds.size();
  EXPECT_EQ(accepted, applicable);
  EXPECT_GT(cases.size(), 3 * applicable);
}

// The key lists of the messages: those before the table, plus psi_min, u_max and on_nonfinite
// (issue 16).
TEST(ControllerParameters, KeyLists) {
  EXPECT_EQ(join_for_test(controller_keys()),
            "name kind K P v_min v_max chi eta psi_min u_max on_nonfinite k c norm "
            "bisection_tolerance bisection_max_steps design discretization L k1 k2 r1 r2 alpha "
            "betas observer");
  EXPECT_EQ(join_for_test(observer_keys()), "kind order L discretization lambda");
  EXPECT_EQ(join_for_test(kind_keys(ControllerKind::kDelayedHosmc)),
            "K P chi eta psi_min u_max on_nonfinite norm bisection_tolerance bisection_max_steps "
            "design discretization observer");
  EXPECT_EQ(join_for_test(kind_keys(ControllerKind::kSuperTwisting)), "c L k1 k2");
  EXPECT_EQ(join_for_test(kind_keys(ControllerKind::kQuasiContinuous)), "alpha betas observer");
  for (const ControllerKind k : kControllerKinds) {
    EXPECT_EQ(parse_controller_kind(to_string(k)), k);
    EXPECT_EQ(not_applicable(k, "observer").empty(), accepts_observer(k));
  }
  EXPECT_FALSE(parse_controller_kind("Hosmc"));
  EXPECT_EQ(not_applicable(ControllerKind::kSmc, "chi"),
            "chi does not apply to kind \"smc\" (its keys: k, c)");
}

TEST(ControllerParameters, SetParameterChecksTypeAndRange) {
  ControllerSpec s;
  set_parameter(s, "chi", std::int64_t{2});
  EXPECT_EQ(s.chi, 2.0);
  set_parameter(s, "observer.discretization", std::string("explicit"));
  EXPECT_EQ(s.observer.discretization, DifferentiatorDiscretization::kExplicit);
  set_parameter(s, "discretization", std::string("semi-implicit"));
  EXPECT_EQ(s.discretization, IlfDiscretization::kSemiImplicit);
  auto message = [&](const char* key, const ParameterValue& v) {
    try {
      set_parameter(s, key, v, std::string("x: ") + key);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(message("chi", std::string("1")), "x: chi must be a number, got a string");
  EXPECT_EQ(message("bisection_max_steps", 2.0),
            "x: bisection_max_steps must be an integer, got a number");
  EXPECT_EQ(message("L", 0.0), "x: L must be a finite number > 0 and <= 1e150, got 0");
  EXPECT_EQ(message("P", Matrix(Matrix::Zero(2, 3))),
            "x: P must be square: it has 2 rows but row 0 has 3 entries");
  EXPECT_EQ(message("norm", std::string("newtn")),
            "x: norm = \"newtn\" is not one of newton | bisection — did you mean \"newton\"?");
  EXPECT_EQ(s.chi, 2.0);  // refused values are not stored
}

// examples/README.md holds controller_parameters_markdown() between its markers.
TEST(ControllerParameters, ReadmeReference) {
  const std::string path = std::string(DHOSMC_SOURCE_DIR) + "/examples/README.md";
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string readme = ss.str();
  const std::string begin = "<!-- controller-keys:", end = "<!-- end controller-keys -->";
  const auto b = readme.find(begin);
  ASSERT_NE(b, std::string::npos) << path;
  const auto body = readme.find('\n', b) + 1;
  const auto e = readme.find(end, body);
  ASSERT_NE(e, std::string::npos) << path;
  const std::string want = controller_parameters_markdown();
  if (std::getenv("DHOSMC_UPDATE_DOCS") != nullptr) {
    readme.replace(body, e - body, want);
    std::ofstream(path) << readme;
    return;
  }
  EXPECT_EQ(readme.substr(body, e - body), want)
      << "examples/README.md is stale: regenerate with DHOSMC_UPDATE_DOCS=1 "
         "build/dhosmc_tests --gtest_filter=ControllerParameters.*";
}

}  // namespace
}  // namespace dhosmc

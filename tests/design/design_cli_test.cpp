// `dhosmc design … --A --b --u-max` and `dhosmc certify … --u-max`: the a-priori control bound of
// the ILF law and the design in a linear plant's coordinates.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "../io/test_util.hpp"
#include "../test_util.hpp"
#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/design/plant_transform.hpp"
#include "dhosmc/error.hpp"

namespace dhosmc {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::fresh_dir;
using testing::read_file;
using testing::run_cli;

Matrix matrix_of(const json& j) {
  Matrix M(j.size(), j[0].size());
  for (std::size_t i = 0; i < j.size(); ++i)
    for (std::size_t k = 0; k < j[i].size(); ++k) M(i, k) = j[i][k].get<double>();
  return M;
}
Vector vector_of(const json& j) {
  Vector v(j.size());
  for (std::size_t i = 0; i < j.size(); ++i) v(i) = j[i].get<double>();
  return v;
}

// max |Kξ| over ξᵀPξ = 1 by sampling: ξ = L⁻ᵀu for unit u (P = LLᵀ), so ξᵀPξ = uᵀu = 1.
double sampled_max(const Matrix& P, const Vector& K, int samples, std::mt19937_64& rng) {
  const int n = static_cast<int>(P.rows());
  const Eigen::LLT<Matrix> llt(P);
  const Matrix Linv_t = llt.matrixL().transpose().solve(Matrix::Identity(n, n));
  const Vector g = Linv_t.transpose() * K;  // Kξ = gᵀu
  std::normal_distribution<double> N;
  double best = 0;
  Vector u(n);
  for (int s = 0; s < samples; ++s) {
    for (int i = 0; i < n; ++i) u(i) = N(rng);
    best = std::max(best, std::abs(g.dot(u)) / u.norm());
  }
  return best;
}

// √(K P⁻¹ Kᵀ) is the maximum of |Kξ| on the ellipsoid: no sample exceeds it, the best of many
// comes within the sampling resolution. The numbers (84.6 for the paper's printed K, P;
// 80.9 for design_homogeneous(4, 1)) are reproduced.
TEST(ControlBound, MaximumOnTheEllipsoid) {
  std::mt19937_64 rng(3);
  const double paper = ilf_control_bound(test::paper_P(), test::paper_K());
  EXPECT_NEAR(paper, 84.6, 0.05);
  const HomogeneousDesign h4 = design_homogeneous(4, 1.0);
  EXPECT_NEAR(ilf_control_bound(h4.P, h4.K), 80.9, 0.05);
  for (int n = 2; n <= 4; ++n) {
    const HomogeneousDesign h = design_homogeneous(n, 2.0);
    const double bound = ilf_control_bound(h.P, h.K);
    const double sampled = sampled_max(h.P, h.K, 200000, rng);
    EXPECT_LE(sampled, bound * (1 + 1e-12)) << n;
    EXPECT_GE(sampled, bound * (n <= 3 ? 0.999 : 0.99)) << n;
  }
  // The graded P of the higher orders: the checked computation succeeds wherever the design does.
  for (int n = 1; n <= 8; ++n)
    for (double rho : {0.5, 1.0, 2.0}) {
      const HomogeneousDesign h = design_homogeneous(n, rho);
      const double b = ilf_control_bound(h.P, h.K);
      EXPECT_TRUE(std::isfinite(b) && b > 0) << n << " " << rho;
    }
  Matrix P = Matrix::Identity(2, 2);
  P(1, 1) = -1;
  EXPECT_THROW(ilf_control_bound(P, Vector::Ones(2)), InputError);
}

TEST(DesignCli, ControlBoundWrittenAndUMaxRefusesEarly) {
  const fs::path dir = fresh_dir("");
  auto r = run_cli({"design", "homogeneous", "--order", "3", "--rho", "2", "--out", "d.json"}, dir,
                   "cd " + testing::sh_quote(dir.string()) + " &&");
  ASSERT_EQ(r.code, 0) << r.err;
  const json d = json::parse(read_file(dir / "d.json"));
  const double bound = ilf_control_bound(matrix_of(d["P"]), vector_of(d["K"]));
  EXPECT_EQ(d["control_bound"].get<double>(), bound);
  EXPECT_NE(r.err.find("a-priori control bound |v| <= sqrt(K P^-1 K^T) = 84.17"), std::string::npos)
      << r.err;
  const std::string cd = "cd " + testing::sh_quote(dir.string()) + " &&";
  r = run_cli(
      {"design", "homogeneous", "--order", "3", "--rho", "2", "--u-max", "50", "--out", "e.json"},
      dir, cd);
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("84.17"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("exceeds --u-max 50"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "e.json"));
  r = run_cli(
      {"design", "homogeneous", "--order", "3", "--rho", "2", "--u-max", "85", "--out", "e.json"},
      dir, cd);
  EXPECT_EQ(r.code, 0) << r.err;
  r = run_cli({"design", "homogeneous", "--order", "3", "--rho", "2", "--u-max", "0"}, dir, cd);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--u-max"), std::string::npos) << r.err;

  // certify prints and writes it, and refuses early the same way.
  r = run_cli({"certify", "d.json", "--chi", "1.1", "--out", "c.json"}, dir, cd);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(json::parse(read_file(dir / "c.json"))["control_bound"].get<double>(), bound);
  EXPECT_NE(r.out.find("a-priori control bound of the ILF law"), std::string::npos) << r.out;
  r = run_cli({"certify", "d.json", "--chi", "1.1", "--u-max", "20", "--out", "c2.json"}, dir, cd);
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("exceeds --u-max 20"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "c2.json"));
}

// The DC motor θ̈ = −20θ̇ + 50u is its own Brunovsky form: T = I, a = (0, −20), β = 50 exactly,
// K_x = K, P_x = P, and the ILF part of u is bounded by the bound / 50.
TEST(DesignCli, DcMotorUserCoordinates) {
  const fs::path dir = fresh_dir("");
  const std::string cd = "cd " + testing::sh_quote(dir.string()) + " &&";
  auto r = run_cli({"design", "homogeneous", "--rho", "2", "--A", "[[0, 1], [0, -20]]", "--b",
                    "[0, 50]", "--out", "m.json"},
                   dir, cd);
  ASSERT_EQ(r.code, 0) << r.err;
  const json d = json::parse(read_file(dir / "m.json"));
  const json& p = d["plant"];
  EXPECT_EQ(matrix_of(p["T"]), Matrix::Identity(2, 2));
  EXPECT_EQ(p["beta"].get<double>(), 50.0);
  EXPECT_EQ(vector_of(p["a"]), Vector((Vector(2) << 0, -20).finished()));
  EXPECT_EQ(vector_of(p["K_x"]), vector_of(d["K"]));
  EXPECT_EQ(matrix_of(p["P_x"]), matrix_of(d["P"]));
  EXPECT_EQ(p["u_bound_ilf"].get<double>(), d["control_bound"].get<double>() / 50);
  // With --u-max between the two bounds: the ILF part of u (bound/50) is what is compared.
  r = run_cli({"design", "homogeneous", "--rho", "2", "--A", "[[0, 1], [0, -20]]", "--b", "[0, 50]",
               "--u-max", "0.1", "--out", "n.json"},
              dir, cd);
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("ILF part of u"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "n.json"));
}

// A general 3×3 plant: the JSON's T, T_inv, a, β satisfy T A T⁻¹ = A_chain + e_n aᵀ and T b = β e_n
// (recomputed here from the written numbers), K_x = Tᵀ K and P_x = Tᵀ P T.
TEST(DesignCli, GeneralPlantCoordinates) {
  const fs::path dir = fresh_dir("");
  const std::string cd = "cd " + testing::sh_quote(dir.string()) + " &&";
  const std::string A_text = "[[1, 2, 0.5], [-1, 0, 3], [0.25, -2, -1]]", b_text = "[1, 0, 2]";
  auto r = run_cli({"design", "lmi", "--rho1", "1", "--rho2", "0.5", "--delta", "1", "--A", A_text,
                    "--b", b_text, "--out", "g.json"},
                   dir, cd);
  ASSERT_EQ(r.code, 0) << r.err;
  const json d = json::parse(read_file(dir / "g.json"));
  const json& p = d["plant"];
  Matrix A(3, 3);
  A << 1, 2, 0.5, -1, 0, 3, 0.25, -2, -1;
  const Vector b = (Vector(3) << 1, 0, 2).finished();
  const Matrix T = matrix_of(p["T"]), Ti = matrix_of(p["T_inv"]);
  Matrix M = shift_matrix(3);
  M.row(2) = vector_of(p["a"]).transpose();
  EXPECT_LT((T * A * Ti - M).norm(), 1e-12 * M.norm());
  EXPECT_LT((T * b - p["beta"].get<double>() * Vector::Unit(3, 2)).norm(), 1e-13 * b.norm());
  EXPECT_NEAR(p["beta"].get<double>(), b.norm(), 1e-14 * b.norm());
  EXPECT_LT((vector_of(p["K_x"]) - T.transpose() * vector_of(d["K"])).norm(),
            1e-13 * T.norm() * vector_of(d["K"]).norm());
  const Matrix Px = T.transpose() * matrix_of(d["P"]) * T;
  EXPECT_LT((matrix_of(p["P_x"]) - Px).norm(), 1e-13 * Px.norm());
  EXPECT_LE(p["residual"].get<double>(), kMaxChainFormResidual);
}

TEST(DesignCli, BadPlantsRefusedBeforeTheDesign) {
  const fs::path dir = fresh_dir("");
  const std::string cd = "cd " + testing::sh_quote(dir.string()) + " &&";
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases{
      {{"--A", "[[1, 0], [0, 2]]", "--b", "[1, 0]"}, "not controllable"},
      {{"--A", "[[0, 1], [0]]", "--b", "[0, 1]"}, "--A[1] has 1 entries, row 0 has 2"},
      {{"--A", "[[0, 1], [0, 1]]"}, "--A and --b go together"},
      {{"--A", "[[0, 1], [0, 1]", "--b", "[0, 1]"}, "--A: not a TOML/JSON array literal"},
      {{"--A", "[[0, 1], [0, \"x\"]]", "--b", "[0, 1]"}, "--A[1][1] must be a number"},
      {{"--A", "[[0, 1], [0, 0]]", "--b", "[0, 1, 2]"}, "plant.b must have 2 entries"},
      {{"--A", "[[0, 1, 0], [0, 0, 1]]", "--b", "[0, 1]"}, "plant.A must be square, got 2x3"},
      {{"--A", "[[0, 1], [0, 0]]", "--b", "[0, 1]", "--order", "3"},
       "--order 3 does not match the order 2 of --A"},
      {{"--A", "[[0, 1e-9], [0, 0]]", "--b", "[0, 1]"}, "cond(T) = 1e09 exceeds the limit 1e08"},
  };
  for (const auto& [extra, message] : cases) {
    std::vector<std::string> args{"design", "homogeneous", "--rho", "2", "--out", "x.json"};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto r = run_cli(args, dir, cd);
    EXPECT_EQ(r.code, 2) << message << ": " << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "x.json")) << message;
  }
  const auto r = run_cli({"design", "homogeneous", "--rho", "2"}, dir, cd);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--order is required"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace dhosmc

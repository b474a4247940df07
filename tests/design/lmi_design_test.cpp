#include "dhosmc/design/lmi_design.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <tuple>

#include "dhosmc/design/certificate.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/io/design_file.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"

namespace dhosmc {
namespace {

double min_eig(const Matrix& M) {
  return Eigen::SelfAdjointEigenSolver<Matrix>(0.5 * (M + M.transpose()), Eigen::EigenvaluesOnly)
      .eigenvalues()
      .minCoeff();
}

// Small orders: the X, Y written satisfy (LMI_imp_Rn) strictly in the original variables, by
// plain double eigenvalues (well-conditioned there; lmi_exact_check.py checks n ≤ 6 exactly).
// Before the strict Schur margin, n = 2, ϱ = (1, 0.5, 1) gave −3.1e-9 for [XG+GX X; X I].
TEST(LmiDesign, SmallOrdersHoldStrictlyInOriginalVariables) {
  for (int n = 2; n <= 4; ++n)
    for (auto [rho1, rho2, Delta] : {std::tuple{1.0, 0.5, 1.0}, {2.0, 0.1, 2.0}, {0.5, 0.1, 1.0}}) {
      const LmiDesign d = design_lmi(n, rho1, rho2, Delta);
      const Matrix A = shift_matrix(n), G = dilation_generator(n);
      const Vector b = input_vector(n);
      const Matrix XG = d.X * G + G * d.X;
      const Matrix U =
          d.X * A.transpose() + A * d.X + d.Y * b.transpose() + b * d.Y.transpose() + rho1 * XG;
      Matrix L1(n + 1, n + 1), L2(2 * n, 2 * n);
      L1 << U, b, b.transpose(), Matrix::Constant(1, 1, -rho2);
      L2 << XG, d.X, d.X, Matrix::Identity(n, n);
      const double eps = 1e-12;
      EXPECT_GT(min_eig(d.X), eps * d.X.norm()) << n;
      EXPECT_GT(min_eig(-L1), eps * L1.norm()) << n << " " << rho1;
      EXPECT_GT(min_eig(L2), eps * L2.norm()) << n << " " << rho1;
      EXPECT_LE((d.K - d.P * d.Y).norm(), 1e-9 * d.K.norm()) << n;  // K = YX⁻¹
    }
}

// Every order 2…12 is strictly feasible (eliminating Y and the change X = D_r(c)X̃D_r(c) show that
// feasibility depends on n alone): each gives a certified design whose P the
// homogeneous norm accepts, in well under the default CPU budget. The certificate's margins are
// those written, far above their error bound. (tests/design/lmi_exact_check.py re-checks such
// designs in exact rational arithmetic, independently of this certificate.)
TEST(LmiDesign, CertifiedForEveryOrderUpTo12) {
  for (int n = 2; n <= 12; ++n) {
    const double rho1 = 1.0, rho2 = 0.5, Delta = 1.0;
    const LmiDesign d = design_lmi(n, rho1, rho2, Delta);
    const LmiCertificate c = certify_lmi(d.K, d.P, d.T, rho1, rho2);
    ASSERT_TRUE(c.ok) << n << ": " << c.failure;
    EXPECT_EQ(c.Schur, d.margins.at("Schur")) << n;
    EXPECT_EQ(c.Upsilon, d.margins.at("Upsilon")) << n;
    for (const char* k : {"X", "Upsilon", "Schur", "PG+GP"})
      EXPECT_GT(d.margins.at(k), 1e6 * d.margins.at("error_bound")) << n << " " << k;
    EXPECT_LT(d.margins.at("error_bound"), 1e-9) << n;
    EXPECT_NO_THROW(HomogeneousNorm{d.P}) << n;
    EXPECT_EQ(d.P, d.P.transpose()) << n;
    // Theorem 1's certificate is about K, P only: the same K, P in the power-of-two coordinates
    // certify too where double suffices (small n).
    if (n <= 4) EXPECT_TRUE(certify_lmi(d.K, d.P, power_of_two_scaling(d.P), rho1, rho2).ok) << n;
  }
}

// The certificate fails when the mathematics does: the paper's (homogeneous) K, P violate
// (LMI_imp_Rn) (they are a closed form, not an LMI solution), and halving a certified P breaks PG +
// GP ⪰ I.
TEST(LmiDesign, CertificateRejectsViolations) {
  const HomogeneousDesign h = design_homogeneous(3, 2.0);
  const LmiCertificate ch = certify_lmi(h.K, h.P, power_of_two_scaling(h.P), 1.0, 0.5);
  EXPECT_FALSE(ch.ok);
  EXPECT_LT(ch.Schur, 0.0);
  EXPECT_NE(ch.failure.find("PG+GP-I"), std::string::npos) << ch.failure;
  const LmiDesign d = design_lmi(3, 1.0, 0.5, 1.0);
  const LmiCertificate half = certify_lmi(d.K, Matrix(0.25 * d.P), d.T, 1.0, 0.5);
  EXPECT_FALSE(half.ok);
  EXPECT_LT(half.Schur, 0.0);
  // ϱ2 ten times smaller than designed: [Π̂ Pb; bᵀP −ϱ2] ⪯ 0 needs ϱ2 ≥ bᵀP(−Π̂)⁻¹Pb.
  EXPECT_FALSE(certify_lmi(d.K, d.P, d.T, 1.0, 0.05 * d.margins.at("Upsilon")).ok);
}

// issue 13: this point made CSDP loop for ever in its step shortening; whatever happens, the
// design returns within its CPU budget, certified or refused.
TEST(LmiDesign, FormerHangReturnsWithinBudget) {
  const auto t0 = std::chrono::steady_clock::now();
  try {
    const LmiDesign d = design_lmi(7, 0.5, 0.1, 1.0);
    EXPECT_TRUE(certify_lmi(d.K, d.P, d.T, 0.5, 0.1).ok);
  } catch (const NumericalError& e) {
    SUCCEED() << e.what();
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0);
  LmiOptions tiny;
  tiny.time_limit_s = 1e-3;
  tiny.solve_time_limit_s = 1e-3;
  try {
    design_lmi(12, 1.0, 0.5, 1.0, tiny);
    ADD_FAILURE() << "no time limit";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("time limit"), std::string::npos) << e.what();
  }
}

TEST(LmiDesign, RejectsBadParameters) {
  EXPECT_THROW(design_lmi(3, 0.4, 0.5, 1.0), InputError);  // ϱ1 ≤ ϱ2Δ²
  EXPECT_THROW(design_lmi(3, 1.0, -0.5, 1.0), InputError);
  EXPECT_THROW(design_lmi(0, 1.0, 0.5, 1.0), InputError);
  EXPECT_THROW(design_lmi(3, 1.0, 0.5, 0.0), InputError);
}

TEST(Certificate, PaperDesignAtChi11) {
  const Design d = to_design(design_homogeneous(3, 2.0));
  CertificateOptions o;
  o.chi = 1.1;
  const Certificate c = certify(d, o);
  EXPECT_TRUE(c.Q_feasible);
  EXPECT_FALSE(c.lmi_imp_Rn);  // docs/paper-facts.md §1: the paper's K, P do not meet (LMI_imp_Rn)
  EXPECT_LT(c.lmi_Schur, -1.0);
  EXPECT_EQ(c.lmi_coordinates, "power-of-two diagonal scaling");
  // In the original variables too (X well-conditioned at n = 3).
  const Matrix X = d.P.inverse();
  EXPECT_LT(lmi_margins(X, X * d.K, c.rho1, c.rho2).at("Schur"), -1.0);
  EXPECT_GT(c.xi, 1.0);
  // The χ bound is exactly where e^{1−χ}ξ^{χ+1} crosses 1.
  const double at = std::exp(1.0 - c.chi_min) * std::pow(c.xi, c.chi_min + 1.0);
  EXPECT_NEAR(at, 1.0, 1e-9);
  EXPECT_EQ(c.rhoV_contracts, c.chi > c.chi_min);
}

TEST(Certificate, LmiDesignMeetsTheorem3) {
  const Design d = to_design(design_lmi(3, 1.0, 0.5, 1.0));
  CertificateOptions o;
  o.chi = 1.1;
  const Certificate c = certify(d, o);
  EXPECT_TRUE(c.lmi_imp_Rn);
  EXPECT_EQ(c.lmi_coordinates, "design T");
  EXPECT_EQ(c.lmi_Schur, d.margins.at("Schur"));  // certify works from the design's factors
  ASSERT_TRUE(c.Q_feasible);
  EXPECT_TRUE(c.theorem1);
  // 𝒬 at the γ's is ⪯ 0 up to the solver's tolerance; doubling the γ's gives strict slack.
  EXPECT_LE(c.Q_max_eig, 1e-6);
  EXPECT_TRUE(c.theorem3);
  o.chi = 1.0;
  EXPECT_THROW(certify(d, o), InputError);
}

// ---------------------------------------------------------------- CLI (exit codes, no output)

int run(const std::string& args) {
  const std::string cmd = std::string(DHOSMC_CLI) + " " + args + " >/dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

bool exists(const std::string& path) {
  return std::ifstream(path).good();
}

TEST(CertifyCli, BadInputExitsTwoWithoutOutput) {
  const std::string out = ::testing::TempDir() + "dhosmc_cli_out.json";
  std::remove(out.c_str());
  for (const std::string& a : {
           "design lmi --order 3 --rho1 0.4 --rho2 0.5 --delta 1 --out " + out,
           "design lmi --order 3 --rho1 1 --rho2 -0.5 --delta 1 --out " + out,
           "design lmi --order 0 --rho1 1 --rho2 0.5 --delta 1 --out " + out,
           "design lmi --order 21 --rho1 1 --rho2 0.5 --delta 1 --out " + out,
           "design lmi --order 3 --rho1 1 --rho2 0.5 --delta 0 --out " + out,
           "design lmi --order 3 --rho1 1 --rho2 0.5 --delta 1 --objective nope --out " + out,
           "design homogeneous --order 3 --rho 0 --out " + out,
           "design homogeneous --order 3 --rho 2 --x0 1,2 --out " + out,
           "design homogeneous --order 3 --rho abc --out " + out,
           "design lmi --order 3 --rho1 1 --rho2 0.5 --delta 1 --time-limit 0 --out " + out,
           "certify /nonexistent/design.json --chi 1.1 --out " + out,
       }) {
    EXPECT_EQ(run(a), 2) << a;
    EXPECT_FALSE(exists(out)) << a;
  }
  // Malformed and wrong-content design files.
  const std::string bad = ::testing::TempDir() + "dhosmc_bad_design.json";
  std::ofstream(bad) << "{ \"kind\": \"lmi\", \"n\": 2 ";
  EXPECT_EQ(run("certify " + bad + " --chi 1.1 --out " + out), 2);
  std::ofstream(bad) << R"({"kind":"lmi","n":2,"K":[1,2,3],"P":[[1,0],[0,1]]})";
  EXPECT_EQ(run("certify " + bad + " --chi 1.1 --out " + out), 2);
  EXPECT_FALSE(exists(out));
  std::remove(bad.c_str());
}

// Numerical failures exit 3 and write nothing: a homogeneous P that no double matrix represents
// (issue 13), an LMI design out of time.
TEST(CertifyCli, NumericalFailureExitsThreeWithoutOutput) {
  const std::string out = ::testing::TempDir() + "dhosmc_cli_out3.json";
  std::remove(out.c_str());
  for (const std::string& a : {
           "design homogeneous --order 10 --rho 1 --out " + out,
           "design homogeneous --order 11 --rho 2 --out " + out,
           "design lmi --order 12 --rho1 1 --rho2 0.5 --delta 1 --time-limit 0.001 --out " + out,
       }) {
    EXPECT_EQ(run(a), 3) << a;
    EXPECT_FALSE(exists(out)) << a;
  }
  EXPECT_EQ(run("design lmi --order 12 --rho1 1 --rho2 0.5 --delta 1 --out " + out), 0);
  const Design d = read_design_file(out, 12);
  ASSERT_TRUE(d.T.has_value());
  EXPECT_TRUE(certify_lmi(d.K, d.P, *d.T, *d.rho1, *d.rho2).ok);
  std::remove(out.c_str());
}

TEST(CertifyCli, DesignThenCertify) {
  const std::string design = ::testing::TempDir() + "dhosmc_cli_design.json";
  const std::string cert = ::testing::TempDir() + "dhosmc_cli_cert.json";
  ASSERT_EQ(run("design homogeneous --order 3 --rho 2 --x0 0.1,1,3 --out " + design), 0);
  EXPECT_EQ(read_design_file(design, 3).K(2), -12.0);
  for (const std::string& a :
       {" --chi 0.9", " --chi 1.1 --rho 0.5,1 --delta 1",  // χ ≤ 1; ϱ1 ≤ ϱ2Δ²
        " --chi 1.1 --delta -1", " --chi 1.1 --rho 1", " --chi nan"}) {
    EXPECT_EQ(run("certify " + design + a + " --out " + cert), 2) << a;
    EXPECT_FALSE(exists(cert)) << a;
  }
  EXPECT_EQ(run("certify " + design + " --chi 1.1 --out " + cert), 0);
  EXPECT_TRUE(exists(cert));
  std::remove(design.c_str());
  std::remove(cert.c_str());
}

}  // namespace
}  // namespace dhosmc

#include "dhosmc/design/lmi_design.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "dhosmc/design/certificate.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"

namespace dhosmc {
namespace {

double min_eig(const Matrix& M) {
  return Eigen::SelfAdjointEigenSolver<Matrix>(0.5 * (M + M.transpose()), Eigen::EigenvaluesOnly)
      .eigenvalues()
      .minCoeff();
}

// Independent Eigen check of (LMI_imp_Rn) at the returned X, Y.
TEST(LmiDesign, SatisfiesLmisAndNormConstructs) {
  for (int n = 2; n <= 8; ++n) {
    const double rho1 = 1.0, rho2 = 0.5, Delta = 1.0;
    const LmiDesign d = design_lmi(n, rho1, rho2, Delta);
    const Matrix A = shift_matrix(n), G = dilation_generator(n);
    const Vector b = input_vector(n);
    const Matrix XG = d.X * G + G * d.X;
    const Matrix U =
        d.X * A.transpose() + A * d.X + d.Y * b.transpose() + b * d.Y.transpose() + rho1 * XG;
    Matrix L1(n + 1, n + 1), L2(2 * n, 2 * n);
    L1 << U, b, b.transpose(), Matrix::Constant(1, 1, -rho2);
    L2 << XG, d.X, d.X, Matrix::Identity(n, n);
    EXPECT_GT(min_eig(d.X), 0.0) << n;
    EXPECT_GE(min_eig(-L1), -1e-7 * L1.norm()) << n;
    EXPECT_GE(min_eig(L2), -1e-7 * L2.norm()) << n;
    EXPECT_LE((d.K - d.P * d.Y).norm(), 1e-9 * d.K.norm()) << n;  // K = YX⁻¹
    EXPECT_NO_THROW(HomogeneousNorm{d.P}) << n;
    EXPECT_GT(min_eig(d.P * G + G * d.P), 0.0) << n;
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
  EXPECT_FALSE(c.lmi_imp_Rn);  // notes §1: the paper's K, P do not meet (LMI_imp_Rn)
  EXPECT_LT(c.lmi_Schur, -1.0);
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

TEST(CertifyCli, DesignThenCertify) {
  const std::string design = ::testing::TempDir() + "dhosmc_cli_design.json";
  const std::string cert = ::testing::TempDir() + "dhosmc_cli_cert.json";
  ASSERT_EQ(run("design homogeneous --order 3 --rho 2 --x0 0.1,1,3 --out " + design), 0);
  EXPECT_EQ(read_design_file(design, 3).K(2), -12.0);
  for (const std::string& a : {" --chi 0.9", " --chi 1.1 --rho 0.5,1 --delta 1",  // χ ≤ 1; ϱ1 ≤ ϱ2Δ²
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

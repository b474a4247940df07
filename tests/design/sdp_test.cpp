#include "dhosmc/design/sdp.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <thread>

#include "dhosmc/error.hpp"

namespace dhosmc::sdp {
namespace {

// Lyapunov solution of AᵀP + PA = −I by the Kronecker form (independent of the SDP).
Matrix lyapunov(const Matrix& A) {
  const int n = static_cast<int>(A.rows());
  const Matrix I = Matrix::Identity(n, n);
  Matrix L = Matrix::Zero(n * n, n * n);  // vec(AᵀP + PA) = L vec(P), column-major vec
  for (int c = 0; c < n; ++c)
    for (int r = 0; r < n; ++r)
      for (int k = 0; k < n; ++k) {
        L(c * n + r, c * n + k) += A(k, r);  // (AᵀP)_{rc} = Σ_k A_{kr} P_{kc}
        L(c * n + r, k * n + r) += A(k, c);  // (PA)_{rc} = Σ_k P_{rk} A_{kc}
      }
  const Vector rhs = -Eigen::Map<const Vector>(I.data(), n * n);
  const Vector p = L.fullPivLu().solve(rhs);
  return Eigen::Map<const Matrix>(p.data(), n, n);
}

Result solve_lyapunov(const Matrix& A) {
  const int n = static_cast<int>(A.rows());
  Problem pb;
  const Expr P = pb.symmetric(n, "P");
  pb.add_nsd(A.transpose() * P + P * A + Matrix::Identity(n, n), 0.0, "Lyapunov");
  pb.add_psd(P, 0.0, "P");
  Expr tr = Expr::zero(1, 1);
  for (int i = 0; i < n; ++i) tr = tr + Vector::Unit(n, i).transpose() * P * Vector::Unit(n, i);
  pb.minimize(tr);
  return pb.solve_verified();
}

TEST(Sdp, LyapunovDiagonalAnalyticOptimum) {
  const Matrix A = Vector(Eigen::Vector3d(-1, -2, -5)).asDiagonal();
  testing::internal::CaptureStdout();
  const Result r = solve_lyapunov(A);
  EXPECT_EQ(testing::internal::GetCapturedStdout(), "");  // CSDP prints nothing
  EXPECT_EQ(r.status, Status::kSolved);
  EXPECT_NEAR(r.objective, 0.5 + 0.25 + 0.1, 1e-6);  // P* = diag(1/(2a_i))
}

TEST(Sdp, LyapunovGeneralMatchesLyapunovEquation) {
  Matrix A(3, 3);
  A << -1, 2, 0, 0, -3, 1, 1, 0, -2;
  const Result r = solve_lyapunov(A);
  const Matrix Pl = lyapunov(A);
  EXPECT_NEAR(r.objective, Pl.trace(), 1e-6 * Pl.trace());
  for (const ConstraintReport& c : r.constraints) EXPECT_TRUE(c.ok) << c.name;
}

TEST(Sdp, InfeasibleIsReportedNotFatal) {
  Problem pb;
  const Expr P = pb.symmetric(2, "P");
  const Matrix I = Matrix::Identity(2, 2);
  pb.add_nsd(I.transpose() * P + P * I + I, 0.0, "unstable Lyapunov");  // 2P ⪯ −I ...
  pb.add_psd(P, 1.0, "P >= I");                                         // ... and P ⪰ I
  const Result r = pb.solve();
  EXPECT_EQ(r.status, Status::kInfeasible) << r.message;
  EXPECT_EQ(r.csdp_code, 2);
  EXPECT_THROW(pb.solve_verified(), NumericalError);
}

TEST(Sdp, UnusedVariablesAreEliminated) {
  Problem pb;
  const Expr unused = pb.scalar("unused");
  const Expr t = pb.scalar("t");
  const Expr also_unused = pb.matrix(2, 3, "W");
  pb.add_psd(t - Matrix::Constant(1, 1, 3.0), 0.0, "t >= 3");
  pb.minimize(t);
  const Result r = pb.solve_verified();
  EXPECT_NEAR(r.value(t)(0, 0), 3.0, 1e-6);
  EXPECT_EQ(r.value(unused)(0, 0), 0.0);
  EXPECT_EQ(r.value(also_unused).norm(), 0.0);

  Problem q;
  const Expr free_cost = q.scalar("free");
  const Expr s = q.scalar("s");
  q.add_psd(s, 0.0, "s >= 0");
  q.minimize(s + free_cost);
  EXPECT_EQ(q.solve().status, Status::kUnbounded);
}

// min tr(P) + tr(Q) s.t. [P I; I Q] ⪰ 0 ⇔ Q ⪰ P⁻¹: optimum 2n at P = Q = I.
TEST(Sdp, BlockMatrixExpression) {
  const int n = 3;
  Problem pb;
  const Expr P = pb.symmetric(n, "P"), Q = pb.symmetric(n, "Q");
  const Expr I = Expr::identity(n);
  pb.add_psd(block({{P, I}, {I.transpose(), Q}}), 0.0, "[P I; I Q]");
  Expr cost = Expr::zero(1, 1);
  for (int i = 0; i < n; ++i)
    cost = cost + Vector::Unit(n, i).transpose() * (P + Q) * Vector::Unit(n, i);
  pb.minimize(cost);
  const Result r = pb.solve_verified();
  EXPECT_NEAR(r.objective, 2.0 * n, 1e-6);
  EXPECT_LE((r.value(P) - Matrix::Identity(n, n)).norm(), 1e-3);

  // Schur complement with a rectangular variable: min t s.t. [t, (Y−a)ᵀ; Y−a, I] ⪰ 0 and
  // Y ≥ c componentwise via diagonal blocks → t* = Σ max(c_i − a_i, 0)².
  Problem sc;
  const Expr Y = sc.matrix(2, 1, "Y");
  const Expr t = sc.scalar("t");
  Matrix a(2, 1), c(2, 1);
  a << 1, 1;
  c << 3, -5;
  const Expr d = Y - a;
  sc.add_psd(block({{t, d.transpose()}, {d, Expr::identity(2)}}), 0.0, "Schur");
  for (int i = 0; i < 2; ++i)
    sc.add_psd(Vector::Unit(2, i).transpose() * (Y - c), 0.0, "Y_i >= c_i");
  sc.minimize(t);
  EXPECT_NEAR(sc.solve_verified().objective, 4.0, 1e-6);
}

// A strict inequality whose margin is below the verification resolution is not accepted.
TEST(Sdp, VerificationRejectsUnresolvableMargin) {
  Problem pb;
  const Expr P = pb.symmetric(2, "P");
  pb.add_psd(P, 1e-14, "P > 0 (margin too small)");
  pb.add_nsd(P - Matrix::Identity(2, 2), 0.0, "P <= I");
  pb.minimize(Vector::Unit(2, 0).transpose() * P * Vector::Unit(2, 0) +
              Vector::Unit(2, 1).transpose() * P * Vector::Unit(2, 1));  // optimum on the margin
  const Result r = pb.solve();
  EXPECT_EQ(r.status, Status::kVerificationFailed) << r.message;
  EXPECT_THROW(pb.solve_verified(), NumericalError);
}

TEST(Sdp, RejectsMalformedModels) {
  Problem pb;
  const Expr M = pb.matrix(2, 2, "M");
  EXPECT_THROW(pb.add_psd(M, 0.0, "asymmetric"), std::invalid_argument);
  EXPECT_THROW(pb.add_psd(pb.matrix(2, 3, "R"), 0.0, "not square"), std::invalid_argument);
  EXPECT_THROW(block({{M, Expr::identity(3)}}), std::invalid_argument);
  // The same scalar twice (x1 and x2 only as x1 + x2): linearly dependent.
  Problem dep;
  const Expr x1 = dep.scalar("x1"), x2 = dep.scalar("x2");
  dep.add_psd(x1 + x2, 0.0, "x1 + x2 >= 0");
  EXPECT_THROW(dep.solve(), std::invalid_argument);
}

// The child process changes nothing but the time limit: the same answer to the last bit as in
// this process; a limit too small for the solve is a kTimeout, reported, not waited for.
TEST(Sdp, ChildProcessGivesTheSameAnswerAndHonoursItsLimit) {
  const int n = 10;
  Matrix A = -2.0 * Matrix::Identity(n, n);
  for (int i = 0; i + 1 < n; ++i) A(i, i + 1) = 1.0;
  Problem pb;
  const Expr P = pb.symmetric(n, "P");
  pb.add_nsd(A.transpose() * P + P * A + Matrix::Identity(n, n), 0.0, "Lyapunov");
  pb.add_psd(P, 0.0, "P");
  Expr tr = Expr::zero(1, 1);
  for (int i = 0; i < n; ++i) tr = tr + Vector::Unit(n, i).transpose() * P * Vector::Unit(n, i);
  pb.minimize(tr);
  SolverOptions here, child;
  here.time_limit_s = 0;
  child.time_limit_s = 30;
  const Result a = pb.solve(here), b = pb.solve(child);
  ASSERT_TRUE(a.ok()) << a.message;
  ASSERT_TRUE(b.ok()) << b.message;
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.csdp_code, b.csdp_code);
  EXPECT_GT(b.cpu_time_s, 0.0);
  SolverOptions tiny;
  tiny.time_limit_s = 1e-6;
  const Result c = pb.solve(tiny);
  EXPECT_EQ(c.status, Status::kTimeout) << c.message;
  EXPECT_NE(c.message.find("time limit"), std::string::npos) << c.message;
  EXPECT_LT(c.time_s, 2.0);
}

TEST(Sdp, ConcurrentSolvesAreSerialized) {
  const Matrix A = Vector(Eigen::Vector3d(-1, -2, -5)).asDiagonal();
  double v1 = 0, v2 = 0;
  std::thread t1([&] { v1 = solve_lyapunov(A).objective; });
  std::thread t2([&] { v2 = solve_lyapunov(2.0 * A).objective; });
  t1.join();
  t2.join();
  EXPECT_NEAR(v1, 0.85, 1e-6);
  EXPECT_NEAR(v2, 0.425, 1e-6);
}

}  // namespace
}  // namespace dhosmc::sdp

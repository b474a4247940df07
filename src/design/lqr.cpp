#include "dhosmc/design/lqr.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstddef>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "dhosmc/design/plant_transform.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"

// SLICOT (Fortran, no header): the algebraic Riccati equation by deflating subspaces. The six
// trailing arguments are gfortran's hidden lengths of DICO, JOBB, FACT, UPLO, JOBL and SORT;
// BWORK is a Fortran LOGICAL array (4-byte integers under gfortran).
extern "C" void sb02od_(const char* dico, const char* jobb, const char* fact, const char* uplo,
                        const char* jobl, const char* sort, const int* n, const int* m,
                        const int* p, const double* a, const int* lda, const double* b,
                        const int* ldb, double* q, const int* ldq, double* r, const int* ldr,
                        const double* l, const int* ldl, double* rcond, double* x, const int* ldx,
                        double* alfar, double* alfai, double* beta, double* s, const int* lds,
                        double* t, const int* ldt, double* u, const int* ldu, const double* tol,
                        int* iwork, double* dwork, const int* ldwork, int* bwork, int* info,
                        std::size_t, std::size_t, std::size_t, std::size_t, std::size_t,
                        std::size_t);

// SLICOT: the Lyapunov equation op(A)ᵀX + X op(A) = scale·C by Bartels–Stewart (for the Newton
// refinement below). Hidden lengths of DICO, JOB, FACT, TRANA at the end.
extern "C" void sb03md_(const char* dico, const char* job, const char* fact, const char* trana,
                        const int* n, double* a, const int* lda, double* u, const int* ldu,
                        double* c, const int* ldc, double* scale, double* sep, double* ferr,
                        double* wr, double* wi, int* iwork, double* dwork, const int* ldwork,
                        int* info, std::size_t, std::size_t, std::size_t, std::size_t);

namespace dhosmc {
namespace {

// AᵀX + XA − X b R⁻¹ bᵀ X + Q and its relative size (kMaxLqrResidual's measure).
double care_residual(const Matrix& A, const Vector& b, const Matrix& Q, double R, const Matrix& X,
                     Matrix* res = nullptr) {
  const Vector Xb = X * b;
  const Matrix r = A.transpose() * X + X * A - Xb * Xb.transpose() / R + Q;
  const double scale = 2 * A.norm() * X.norm() + Xb.squaredNorm() / R + Q.norm();
  if (res) *res = r;
  return r.norm() / std::max(scale, 1e-300);
}

// One Newton (Kleinman) step in correction form: (A − bK)ᵀΔ + Δ(A − bK) = −res(X), K = bᵀX/R,
// solved by SB03MD. Returns false when SB03MD fails (X is then kept as it is).
bool newton_step(const Matrix& A, const Vector& b, double R, const Matrix& X, const Matrix& res,
                 Matrix& X_new) {
  const int n = static_cast<int>(A.rows());
  Matrix Ac = A - b * (b.transpose() * X / R), U(n, n), C = -res;
  C = 0.5 * (C + C.transpose()).eval();
  double scale = 0, sep = 0, ferr = 0;
  std::vector<double> wr(n), wi(n), dwork(static_cast<std::size_t>(std::max(n * n, 3 * n) + 8 * n));
  std::vector<int> iwork(static_cast<std::size_t>(n * n));
  const int ldwork = static_cast<int>(dwork.size());
  int info = 0;
  sb03md_("C", "X", "N", "N", &n, Ac.data(), &n, U.data(), &n, C.data(), &n, &scale, &sep, &ferr,
          wr.data(), wi.data(), iwork.data(), dwork.data(), &ldwork, &info, 1, 1, 1, 1);
  if (info != 0 || !(scale > 0)) return false;
  X_new = X + C / scale;
  X_new = 0.5 * (X_new + X_new.transpose()).eval();
  return X_new.allFinite();
}

std::string complex_text(std::complex<double> z) {
  if (z.imag() == 0) return shortest_number(z.real());
  return shortest_number(z.real()) + (z.imag() < 0 ? " - " : " + ") +
         shortest_number(std::abs(z.imag())) + "i";
}

void check_weights(int n, const Matrix& Q, double R, const std::string& prefix) {
  const std::string kq = prefix + "Q", kr = prefix + "R";
  if (Q.rows() != n || Q.cols() != n)
    throw InputError(kq + " must be " + std::to_string(n) + "x" + std::to_string(n) +
                     " (the plant's order), got " + std::to_string(Q.rows()) + "x" +
                     std::to_string(Q.cols()));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      if (!std::isfinite(Q(i, j)))
        throw InputError(kq + " has a non-finite entry at (" + std::to_string(i + 1) + ", " +
                         std::to_string(j + 1) + ")");
  // Symmetric to rounding of the written numbers (the solver reads one triangle only).
  const double qn = Q.cwiseAbs().maxCoeff();
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < j; ++i)
      if (std::abs(Q(i, j) - Q(j, i)) > 1e-12 * qn)
        throw InputError(kq + " must be symmetric: Q(" + std::to_string(i + 1) + ", " +
                         std::to_string(j + 1) + ") = " + shortest_number(Q(i, j)) + " but Q(" +
                         std::to_string(j + 1) + ", " + std::to_string(i + 1) +
                         ") = " + shortest_number(Q(j, i)));
  const double lmin =
      Eigen::SelfAdjointEigenSolver<Matrix>(Q, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
  if (lmin < -1e-12 * std::max(qn, 1e-300) * n)
    throw InputError(kq + " must be positive semidefinite, its smallest eigenvalue is " +
                     format_g6(lmin));
  if (!std::isfinite(R) || !(R > 0))
    throw InputError(kr + " must be a finite number > 0, got " + shortest_number(R));
}

}  // namespace

LqrGain lqr_gain(const Matrix& A, const Vector& b, const Matrix& Q, double R,
                 const std::string& key_prefix) {
  // Stabilizable: the uncontrollable block of the staircase (the trailing one of H) must be
  // Hurwitz; its eigenvalues are the uncontrollable modes.
  const Staircase st = controllability_staircase(A, b);
  const int n = static_cast<int>(A.rows());
  check_weights(n, Q, R, key_prefix);
  if (st.ncont < n) {
    const int m = n - st.ncont;
    const Eigen::VectorXcd ev =
        Eigen::EigenSolver<Matrix>(st.H.bottomRightCorner(m, m), false).eigenvalues();
    for (int i = 0; i < m; ++i)
      if (ev(i).real() >= 0)
        throw InputError(
            "plant.A, plant.b: the pair is not stabilizable: the mode " + complex_text(ev(i)) +
            " is not controllable (SLICOT AB01MD: controllable "
            "dimension " +
            std::to_string(st.ncont) + " < n = " + std::to_string(n) + "), so no LQR gain exists");
  }
  // A stabilizing solution needs every mode on the imaginary axis observable through Q
  // (Hautus: Q v ≠ 0 for A v = λ v, Re λ = 0).
  {
    Eigen::EigenSolver<Matrix> es(A);
    const double an = std::max(A.norm(), 1e-300);
    for (int i = 0; i < n; ++i) {
      if (std::abs(es.eigenvalues()(i).real()) > 1e-10 * an) continue;
      const Eigen::VectorXcd v = es.eigenvectors().col(i);
      if ((Q.cast<std::complex<double>>() * v).norm() <=
          1e-10 * std::max(Q.norm(), 1e-300) * v.norm())
        throw InputError(key_prefix + "Q: the mode " + complex_text(es.eigenvalues()(i)) +
                         " of plant.A lies on the imaginary axis and is not seen by Q (Q v = 0 "
                         "for its eigenvector), so no stabilizing LQR gain exists");
    }
  }

  const int m = 1, p = 1, one = 1, n2 = 2 * n, lds = 2 * n + 1;
  Matrix Qw = Q, X(n, n);
  double Rw = R, rcond = 0, l_dummy = 0;
  const double tol = 0.0;
  std::vector<double> alfar(n2), alfai(n2), beta(n2);
  std::vector<double> S(static_cast<std::size_t>(lds) * lds), T(static_cast<std::size_t>(lds) * n2),
      U(static_cast<std::size_t>(n2) * n2);
  std::vector<int> iwork(std::max(1, n2)), bwork(n2);
  const int ldwork = std::max({7 * (2 * n + 1) + 16, 16 * n, 2 * n + m, 3 * m}) + 64 * n;
  std::vector<double> dwork(static_cast<std::size_t>(ldwork));
  int info = 0;
  sb02od_("C", "B", "N", "U", "Z", "S", &n, &m, &p, A.data(), &n, b.data(), &n, Qw.data(), &n, &Rw,
          &one, &l_dummy, &one, &rcond, X.data(), &n, alfar.data(), alfai.data(), beta.data(),
          S.data(), &lds, T.data(), &lds, U.data(), &n2, &tol, iwork.data(), dwork.data(), &ldwork,
          bwork.data(), &info, 1, 1, 1, 1, 1, 1);
  if (info != 0)
    throw NumericalError("lqr: SLICOT SB02OD failed (INFO = " + std::to_string(info) +
                         (info == 1   ? ": the extended pencil is singular"
                          : info <= 3 ? ": the QZ algorithm or its reordering failed"
                          : info == 4 ? ": rounding moved eigenvalues across the imaginary axis"
                          : info == 5 ? ": the stable subspace does not have dimension n"
                                      : ": the solution's linear system is singular") +
                         ")");
  X = 0.5 * (X + X.transpose()).eval();

  // The Schur-vector solution has a residual of ~cond·eps; up to two Newton steps bring it to
  // the rounding of the residual's own evaluation, each kept only if it lowers the residual.
  LqrGain g;
  Matrix res;
  g.residual = care_residual(A, b, Q, R, X, &res);
  for (int step = 0; step < 2; ++step) {
    Matrix X1, res1;
    if (!newton_step(A, b, R, X, res, X1)) break;
    const double r1 = care_residual(A, b, Q, R, X1, &res1);
    if (!(r1 < g.residual)) break;
    X = X1;
    res = res1;
    g.residual = r1;
  }
  g.X = X;
  g.K = b.transpose() * X / R;
  if (!(g.residual <= kMaxLqrResidual))
    throw NumericalError("lqr: the Riccati solution fails its check: relative residual " +
                         shortest_number(g.residual) + " > " + shortest_number(kMaxLqrResidual) +
                         " (SB02OD's RCOND = " + shortest_number(rcond) + ")");
  const double xmin =
      Eigen::SelfAdjointEigenSolver<Matrix>(X, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
  if (xmin < -1e-10 * std::max(X.norm(), 1e-300))
    throw NumericalError(
        "lqr: the Riccati solution is not positive semidefinite (smallest "
        "eigenvalue " +
        shortest_number(xmin) + ")");
  const Eigen::VectorXcd cl =
      Eigen::EigenSolver<Matrix>(A - b * g.K.transpose(), false).eigenvalues();
  g.max_real_eig = cl.real().maxCoeff();
  if (!(g.max_real_eig < 0))
    throw NumericalError("lqr: the closed loop A − bK is not Hurwitz (eigenvalue with real part " +
                         shortest_number(g.max_real_eig) + ")");
  return g;
}

}  // namespace dhosmc

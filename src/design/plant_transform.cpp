#include "dhosmc/design/plant_transform.hpp"

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/LU>
#include <Eigen/SVD>

#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"

// SLICOT (Fortran, no header): the orthogonal controllability staircase of a single-input pair.
// The trailing argument is gfortran's hidden length of the CHARACTER argument JOBZ.
extern "C" void ab01md_(const char* jobz, const int* n, double* a, const int* lda, double* b,
                        int* ncont, double* z, const int* ldz, double* tau, const double* tol,
                        double* dwork, const int* ldwork, int* info, std::size_t jobz_len);

namespace dhosmc {
namespace {

std::string dims(Eigen::Index r, Eigen::Index c) {
  return std::to_string(r) + "x" + std::to_string(c);
}

void check_finite(const Matrix& M, const std::string& key) {
  for (Eigen::Index j = 0; j < M.cols(); ++j)
    for (Eigen::Index i = 0; i < M.rows(); ++i)
      if (!std::isfinite(M(i, j)))
        throw InputError(key + " has a non-finite entry " + shortest_number(M(i, j)) + " at (" +
                         std::to_string(i + 1) + ", " + std::to_string(j + 1) + ")");
}

}  // namespace

void check_linear_plant(const Matrix& A, const Vector& b) {
  if (A.rows() != A.cols())
    throw InputError("plant.A must be square, got " + dims(A.rows(), A.cols()));
  const Eigen::Index n = A.rows();
  if (n < 1 || n > kMaxOrder)
    throw InputError("plant.A has order " + std::to_string(n) + ", supported are 1.." +
                     std::to_string(kMaxOrder));
  if (b.size() != n)
    throw InputError("plant.b must have " + std::to_string(n) + " entries (plant.A is " +
                     dims(n, n) + "), got " + std::to_string(b.size()));
  check_finite(A, "plant.A");
  check_finite(b, "plant.b");
}

Staircase controllability_staircase(const Matrix& A, const Vector& b) {
  check_linear_plant(A, b);
  const int n = static_cast<int>(A.rows());
  Staircase s;
  s.H = A;
  s.Z.resize(n, n);
  Vector bh = b, tau(n);
  int info = 0;
  const int ldwork = 64 * n + 64;
  std::vector<double> dwork(static_cast<std::size_t>(ldwork));
  const double tol = 0.0;  // AB01MD's default
  ab01md_("I", &n, s.H.data(), &n, bh.data(), &s.ncont, s.Z.data(), &n, tau.data(), &tol,
          dwork.data(), &ldwork, &info, 1);
  if (info != 0) throw NumericalError("SLICOT AB01MD failed (INFO = " + std::to_string(info) + ")");
  s.tau = bh(0);
  return s;
}

namespace {

// A = shift + e_n aᵀ and b = β e_n, bit for bit.
bool is_brunovsky(const Matrix& A, const Vector& b) {
  const Eigen::Index n = A.rows();
  for (Eigen::Index i = 0; i + 1 < n; ++i) {
    if (b(i) != 0.0) return false;
    for (Eigen::Index j = 0; j < n; ++j)
      if (A(i, j) != (j == i + 1 ? 1.0 : 0.0)) return false;
  }
  return b(n - 1) != 0.0;
}

double condition_2(const Matrix& T) {
  const Vector s = Eigen::JacobiSVD<Matrix>(T).singularValues();
  return s(0) / s(s.size() - 1);
}

}  // namespace

double chain_form_residual(const ChainForm& form, const Matrix& A, const Vector& b) {
  const Eigen::Index n = A.rows();
  if (form.T.rows() != n || form.T.cols() != n || form.T_inv.rows() != n ||
      form.T_inv.cols() != n || form.a.size() != n || b.size() != n || A.cols() != n)
    throw InputError("chain_form_residual: the form's sizes do not match plant.A (" +
                     dims(A.rows(), A.cols()) + ") and plant.b (" + std::to_string(b.size()) + ")");
  Matrix M = shift_matrix(static_cast<int>(n));
  M.row(n - 1) = form.a.transpose();
  const double tn = form.T.norm();
  const double rA = (form.T * A - M * form.T).norm() / (tn * (A.norm() + M.norm()));
  Vector e = form.T * b;
  e(n - 1) -= form.beta;
  const double rb = e.norm() / (tn * b.norm());
  const double ri = (form.T * form.T_inv - Matrix::Identity(n, n)).norm() /
                    (std::sqrt(static_cast<double>(n)) * form.cond_T);
  return std::max({rA, rb, ri});
}

ChainForm chain_form(const Matrix& A, const Vector& b, double cond_limit) {
  check_linear_plant(A, b);
  if (!(cond_limit >= 1.0))
    throw InputError("chain_form: the condition limit must be >= 1, got " +
                     shortest_number(cond_limit));
  const int n = static_cast<int>(A.rows());
  ChainForm f;
  if (is_brunovsky(A, b)) {
    f.T = Matrix::Identity(n, n);
    f.T_inv = f.T;
    f.a = A.row(n - 1).transpose();
    f.beta = b(n - 1);
    f.cond_T = 1.0;
  } else {
    const Staircase st = controllability_staircase(A, b);
    const Matrix& H = st.H;
    const Matrix& Z = st.Z;
    if (st.ncont < n)
      throw InputError(
          "plant.A, plant.b: the pair is not controllable: SLICOT AB01MD finds a "
          "controllable subspace of dimension " +
          std::to_string(st.ncont) + " < n = " + std::to_string(n));
    // The flat output t₁ = e_nᵀ/∏h_{k+1,k} (the rows t₁H^k vanish on H^j e_1 for j < n−1 − k,
    // since H^j e_1 has nonzeros only in its leading j+1 entries): T_h = [t₁; t₁H; …; t₁H^{n−1}]
    // is anti-triangular and T_h e_1 = e_n, so T = T_h Zᵀ gives T b = τ e_n. The sign of τ is
    // moved into T so that β = |τ| = ‖b‖₂.
    double prod = st.tau < 0 ? -1.0 : 1.0;
    for (int k = 0; k + 1 < n; ++k) prod *= H(k + 1, k);
    if (!std::isfinite(1.0 / prod) || prod == 0.0)
      throw InputError(
          "plant.A, plant.b: the Brunovsky transform is out of floating-point range "
          "(the product of the staircase's subdiagonal is " +
          shortest_number(prod) + ")");
    Matrix Th = Matrix::Zero(n, n);
    Th(0, n - 1) = 1.0 / prod;
    for (int k = 1; k < n; ++k) Th.row(k) = Th.row(k - 1) * H;
    const Eigen::RowVectorXd last = Th.row(n - 1) * H;  // t₁Hⁿ = aᵀ T_h
    Eigen::FullPivLU<Matrix> lu(Th);
    const Matrix Th_inv = lu.inverse();
    f.T = Th * Z.transpose();
    f.T_inv = Z * Th_inv;
    f.a = (last * Th_inv).transpose();
    f.beta = std::abs(st.tau);
    f.cond_T = condition_2(Th);  // Z is orthogonal
  }
  if (!(f.cond_T <= cond_limit))
    throw InputError(
        "plant.A, plant.b: the Brunovsky transform T is badly conditioned: cond(T) = " +
        shortest_number(f.cond_T) + " exceeds the limit " + shortest_number(cond_limit));
  const double r = chain_form_residual(f, A, b);
  if (!(r <= kMaxChainFormResidual))
    throw InputError(
        "plant.A, plant.b: the Brunovsky transform fails its verification: relative "
        "residual " +
        shortest_number(r) + " > " + shortest_number(kMaxChainFormResidual) +
        " (cond(T) = " + shortest_number(f.cond_T) + ")");
  return f;
}

DisturbanceSplit split_disturbance(const ChainForm& form, const Eigen::Ref<const Vector>& delta_x) {
  const Eigen::Index n = form.T.rows();
  if (delta_x.size() != n)
    throw InputError("split_disturbance: the disturbance has " + std::to_string(delta_x.size()) +
                     " entries, the plant has order " + std::to_string(n));
  DisturbanceSplit s;
  s.mismatched = form.T * delta_x;
  s.matched = s.mismatched(n - 1);
  s.mismatched(n - 1) = 0.0;
  return s;
}

}  // namespace dhosmc

// The plant of the paper, eq. (LS): a chain of n integrators
//   ẋ = A x + b (u + d) + δ,   y = x + w,
// with A the upper shift matrix and b = e_n, and the dilation D_r(λ) = diag(λ^n, …, λ^1)
// with generator G_r = diag(n, …, 1).
#pragma once

#include <Eigen/Core>

namespace dhosmc {

/// Largest supported order of the chain of integrators.
inline constexpr int kMaxOrder = 20;

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;
/// Vectors and matrices of size n ≤ kMaxOrder held inline (no heap): the hot path's storage.
using StateVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxOrder, 1>;
using StateMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxOrder, kMaxOrder>;

/// A: ones on the first superdiagonal.
Matrix shift_matrix(int n);
/// b = e_n.
Vector input_vector(int n);
/// G_r = diag(r) with r = (n, n−1, …, 1): the generator of D_r.
Matrix dilation_generator(int n);
/// Weight r_i = n − i (0-based i) of component i.
inline constexpr int weight(int n, int i) {
  return n - i;
}
/// D_r(λ) as a dense matrix.
Matrix dilation(int n, double lambda);

/// Throws InputError unless 1 ≤ n ≤ kMaxOrder.
void check_order(int n);

}  // namespace dhosmc

#include "dhosmc/model/chain.hpp"
#include "dhosmc/error.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace dhosmc {

void check_order(int n) {
  if (n < 1 || n > kMaxOrder)
    raise_error(InputError("order " + std::to_string(n) + " is outside the supported range 1.." +
                           std::to_string(kMaxOrder)));
}

Matrix shift_matrix(int n) {
  check_order(n);
  Matrix A = Matrix::Zero(n, n);
  for (int i = 0; i + 1 < n; ++i) A(i, i + 1) = 1.0;
  return A;
}

Vector input_vector(int n) {
  check_order(n);
  Vector b = Vector::Zero(n);
  b(n - 1) = 1.0;
  return b;
}

Matrix dilation_generator(int n) {
  check_order(n);
  Matrix G = Matrix::Zero(n, n);
  for (int i = 0; i < n; ++i) G(i, i) = weight(n, i);
  return G;
}

Matrix dilation(int n, double lambda) {
  check_order(n);
  Matrix D = Matrix::Zero(n, n);
  for (int i = 0; i < n; ++i) D(i, i) = std::pow(lambda, weight(n, i));
  return D;
}

}  // namespace dhosmc

// What the numeric, sampled and analysis certificate tests share: the paper's design
// (examples/paper.toml K, P), the n = 2 homogeneous design, points on an ellipsoid and the
// dilation D(λ)_ii = λ^{n−i} (0-based).
#pragma once

#include <Eigen/Cholesky>
#include <cmath>
#include <random>

#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/model/chain.hpp"

namespace dhosmc::certificate_fixture {

struct Gains {
  Vector K;
  Matrix P;
};

inline Gains paper() {
  Gains g{Vector(3), Matrix(3, 3)};
  g.K << -310.4, -91.7333, -12.0;
  g.P << 60.2035, 14.0373, 1.1637, 14.0373, 3.4227, 0.3023, 1.1637, 0.3023, 0.0302;
  return g;
}

inline Gains second_order() {
  const HomogeneousDesign h = design_homogeneous(2, 1.0);
  return {h.K, h.P};
}

// A point z with zᵀPz = 1 (uniform direction of the Cholesky factor's image).
inline Vector on_ellipsoid(const Matrix& P, std::mt19937& gen) {
  std::normal_distribution<double> nd;
  Vector s(P.rows());
  for (int i = 0; i < s.size(); ++i) s[i] = nd(gen);
  s.normalize();
  const Matrix U = P.llt().matrixU();
  return U.triangularView<Eigen::Upper>().solve(s);
}

inline Vector dilate(double l, const Vector& z) {
  const int n = static_cast<int>(z.size());
  Vector y = z;
  for (int i = 0; i < n; ++i) y[i] *= std::pow(l, n - i);
  return y;
}

// An analysis matrix P_a the proxy chose for the paper's design at d̄ = 1 (sampled margin −0.73),
// symmetrized.
inline Matrix analysis_P() {
  Matrix Pa(3, 3);
  Pa << 201.73639425469511, 29.874544735541484, 0.98832472679057515, 29.874544735541487,
      6.792288727422414, 0.34103378560576203, 0.98832472679057504, 0.34103378560576203,
      0.047470177752362556;
  return 0.5 * (Pa + Pa.transpose());
}

// The point z = D(v)ẑ − ω of W's sphere {zᵀP_a z = 1}, v > 0 the root of
// (D(v)ẑ − ω)ᵀP_a(D(v)ẑ − ω) = 1 by bisection, independently of the certificate's code (the
// function increases there for the ω used by the tests).
inline Vector point_on_w(const Matrix& Pa, const Vector& zh, const Vector& om) {
  const int n = static_cast<int>(zh.size());
  auto z_of = [&](double v) {
    Vector z(n);
    for (int i = 0; i < n; ++i) z[i] = std::pow(v, n - i) * zh[i] - om[i];
    return z;
  };
  auto F = [&](double v) {
    const Vector z = z_of(v);
    return z.dot(Pa * z);
  };
  double lo = 0.0, hi = 1.0;
  while (F(hi) < 1.0) lo = hi, hi *= 2.0;
  for (int it = 0; it < 200; ++it) {
    const double m = 0.5 * (lo + hi);
    (F(m) < 1.0 ? lo : hi) = m;
  }
  return z_of(0.5 * (lo + hi));
}

// HP + PH, H = diag(n, …, 1).
inline Matrix h_sym(const Matrix& P) {
  const int n = static_cast<int>(P.rows());
  Matrix M = P;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) M(i, j) *= (n - i) + (n - j);
  return M;
}

}  // namespace dhosmc::certificate_fixture

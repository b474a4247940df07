// Shared test fixtures: the paper's matrices and random admissible inputs.
#pragma once

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

#include "dhosmc/model/chain.hpp"
#include "dhosmc/sim/signals.hpp"

namespace dhosmc::test {

/// The paper's printed P (Section 6).
inline Matrix paper_P() {
  Matrix P(3, 3);
  P << 60.2035, 14.0373, 1.1637, 14.0373, 3.4227, 0.3023, 1.1637, 0.3023, 0.0302;
  return P;
}
inline Vector paper_K() {
  Vector K(3);
  K << -310.4, -91.7333, -12.0;
  return K;
}

/// x₀ of Section 6.
inline Vector paper_x0() {
  Vector x0(3);
  x0 << 0.1, 1.0, 3.0;
  return x0;
}

/// The signals of Section 6: d = sin 10t, δ = (0.03 sin 3t, 0.05 cos 5t, 0), w = 0.1·rand().
inline SignalSpec paper_signals() {
  SignalSpec s;
  s.d = "sin(10*t)";
  s.delta = {"0.03*sin(3*t)", "0.05*cos(5*t)", "0"};
  s.w = {"0.1*rand()", "0.1*rand()", "0.1*rand()"};
  return s;
}

inline Vector random_direction(int n, std::mt19937_64& rng) {
  std::normal_distribution<double> N;
  Vector v(n);
  for (int i = 0; i < n; ++i) v[i] = N(rng);
  return v / v.norm();
}

/// A random P ≻ 0 with P G_r + G_r P ≻ 0, condition number up to ~1e3, scaled like D_r(c).
inline Matrix random_admissible_P(int n, std::mt19937_64& rng) {
  for (;;) {
    Matrix B = Matrix::Random(n, n);
    Matrix P = Matrix::Identity(n, n) + 0.3 * (B + B.transpose()) / std::sqrt(double(n));
    Matrix G = Matrix::Zero(n, n);
    for (int i = 0; i < n; ++i) G(i, i) = n - i;
    Eigen::SelfAdjointEigenSolver<Matrix> e1(P), e2(P * G + G * P);
    if (e1.eigenvalues().minCoeff() > 1e-3 && e2.eigenvalues().minCoeff() > 1e-3) {
      const double c = std::uniform_real_distribution<>(0.3, 3.0)(rng);
      Matrix D = Matrix::Zero(n, n);
      for (int i = 0; i < n; ++i) D(i, i) = std::pow(c, n - i);
      return D * P * D;
    }
  }
}

}  // namespace dhosmc::test

#include <vector>

#include "dhosmc/sim/simulator.hpp"

namespace dhosmc::test {

/// Least-squares slope of log(e) against log(h): the observed order of an error e(h).
inline double slope(const std::vector<double>& h, const std::vector<double>& e) {
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < h.size(); ++i) mx += std::log(h[i]), my += std::log(e[i]);
  mx /= h.size(), my /= h.size();
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    sxy += (std::log(h[i]) - mx) * (std::log(e[i]) - my);
    sxx += (std::log(h[i]) - mx) * (std::log(h[i]) - mx);
  }
  return sxy / sxx;
}

/// Keeps every sample of every loop (tests only: memory grows with the run). Vectors a sample
/// does not carry (x_ref without a reference, delta_chain but for a linear plant) stay empty.
struct Recorder : Observer {
  struct Row {
    double t, u, d, V, psi, v;
    bool limited;
    Vector x, y, x_ref;
    double beta_d;
    Vector delta_chain;
  };
  std::vector<std::vector<Row>> loops;
  void on_sample(int loop, const Sample& s) override {
    if (static_cast<int>(loops.size()) <= loop) loops.resize(loop + 1);
    loops[loop].push_back(Row{s.t, s.u, s.d, s.V, s.psi, s.v, s.limited, s.x, s.y,
                              s.x_ref ? Vector(*s.x_ref) : Vector(), s.beta_d,
                              s.delta_chain ? Vector(*s.delta_chain) : Vector()});
  }
};

/// A vector from its entries: vec({1, 2}) (StateVector, or vec<Vector>({…})).
template <class V = StateVector>
V vec(std::initializer_list<double> values) {
  V out(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (double e : values) out[i++] = e;
  return out;
}

}  // namespace dhosmc::test

// design_spec for a linear plant (the box in the plant's x, V at z = T x) and under measurement
// noise (Theorem 3's certified ultimate bound as a specification), the scan over rho on a bound
// that is not monotone in rho, and hard inputs (n = 12, boxes from 1e-6 to 1e6).
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <string>

#include "dhosmc/analysis/run_scenario.hpp"
#include "dhosmc/design/certificate.hpp"
#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/design/plant_transform.hpp"
#include "dhosmc/design/spec_design.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/io/scenario_file.hpp"
#include "dhosmc/model/chain.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"

namespace dhosmc {
namespace {

Specification spec(int n, double U, double T, const Vector& lo, const Vector& hi) {
  Specification s;
  s.n = n;
  s.u_max = U;
  s.settle = T;
  s.lo = lo;
  s.hi = hi;
  return s;
}

Vector vertex_of(const Vector& lo, const Vector& hi, int i) {
  Vector x(lo.size());
  for (int k = 0; k < lo.size(); ++k) x(k) = (i >> k) & 1 ? hi(k) : lo(k);
  return x;
}

std::string arr(const Vector& v) {
  std::ostringstream o;
  o.precision(17);
  o << "[";
  for (int i = 0; i < v.size(); ++i) o << (i ? ", " : "") << v(i);
  o << "]";
  return o.str();
}
std::string arr(const Matrix& M) {
  std::string s = "[";
  for (int i = 0; i < M.rows(); ++i) s += (i ? ", " : "") + arr(Vector(M.row(i).transpose()));
  return s + "]";
}

// The ILF law (kind hosmc, the design's K, P in z) on the plant (linear: the simulator's z = T x
// and u = (v − aᵀz)/β; A empty: the chain), RK4, from x0 for `duration`.
struct LoopRun {
  double max_u = 0, V_end = 0;
};
LoopRun run_loop(const Design& d, const Matrix& A, const Vector& b, const Vector& x0,
                 double duration) {
  const int n = d.n;
  std::ostringstream toml;
  toml.precision(17);
  toml << "[plant]\norder = " << n << "\n";
  if (A.size()) toml << "kind = \"linear\"\nA = " << arr(A) << "\nb = " << arr(b) << "\n";
  toml << "x0 = " << arr(x0) << "\n[signals]\nw = [";
  for (int i = 0; i < n; ++i) toml << (i ? ", " : "") << "\"0\"";
  toml << "]\n[simulation]\nstep = 1e-4\nduration = " << duration
       << "\nmethod = \"rk4\"\n[output]\nfigures = false\n[[controller]]\nkind = \"hosmc\"\n"
       << "name = \"ilf\"\nK = " << arr(d.K) << "\nP = " << arr(d.P) << "\n";
  const ScenarioFile f = read_scenario_text(toml.str(), "<spec plant test>", {});
  TraceRecorder rec(f.scenario);
  run_scenario(f.scenario, {}, rec);
  const Trace& tr = rec.traces().at(0);
  LoopRun r;
  for (double u : tr.u) r.max_u = std::max(r.max_u, std::abs(u));
  r.V_end = tr.V.back();
  return r;
}

// A plant already in Brunovsky form (chain_form: T = I exactly) gives the design of --order bit
// for bit: the same rho, K, P and bounds.
TEST(SpecPlant, ChainFormPlantGivesTheOrderDesignBitForBit) {
  const int n = 3;
  Vector lo(n), hi(n);
  lo << -1, -2, -0.5;
  hi << 1, 2, 0.5;
  for (SpecPreference p : {SpecPreference::kEffort, SpecPreference::kSpeed}) {
    SpecOptions o;
    o.prefer = p;
    Specification s = spec(n, 200, 3, lo, hi);
    const SpecDesign chain = design_spec(s, o);
    s.A = shift_matrix(n);
    s.b = input_vector(n);
    const SpecDesign plant = design_spec(s, o);
    EXPECT_EQ(plant.rho, chain.rho);
    EXPECT_EQ(plant.design.K, chain.design.K);
    EXPECT_EQ(plant.design.P, chain.design.P);
    EXPECT_EQ(plant.settle_bound, chain.settle_bound);
    EXPECT_EQ(plant.control_bound, chain.control_bound);
    EXPECT_EQ(plant.vmax.vertex, chain.vmax.vertex);
    EXPECT_EQ(plant.binding, chain.binding);
    ASSERT_TRUE(plant.plant.has_value());
    EXPECT_EQ(plant.u_plant, 0.0);
  }
}

// A plant with a non-trivial T (cond(T) ≈ 15): max V over the x-box equals the largest V(T v)
// over its vertices (computed here), no random point of the box exceeds it, the bound on |u|
// is (√(KP⁻¹Kᵀ) + max{|aᵀz| : V(z) ≤ V_max})/|β| (the max checked by sampling the level set),
// and the closed loop on the plant from every vertex keeps |u| ≤ that bound and settles.
TEST(SpecPlant, BoxInThePlantsCoordinates) {
  const int n = 3;
  Matrix A(n, n);
  A << -1, 2, 0, 0.5, -3, 1, 0, 1, 0.5;
  Vector b(n), lo(n), hi(n);
  b << 1, 0, 1;
  lo << -1, -0.5, -2;
  hi << 1, 0.5, 2;
  Specification s = spec(n, 50, 4, lo, hi);
  s.A = A;
  s.b = b;
  const SpecDesign r = design_spec(s);
  ASSERT_TRUE(r.plant.has_value());
  const ChainForm f = chain_form(A, b);
  EXPECT_EQ(r.plant->T, f.T);
  EXPECT_GT(f.cond_T, 5.0);  // not a box in z
  const HomogeneousNorm V(r.design.P);
  double vmax = 0;
  for (int i = 0; i < (1 << n); ++i) vmax = std::max(vmax, V(Vector(f.T * vertex_of(lo, hi, i))));
  EXPECT_EQ(vmax, r.vmax.V);
  EXPECT_NEAR(r.settle_bound, vmax / r.rho, 1e-15 * r.settle_bound);
  EXPECT_LE(r.settle_bound, 4.0);
  EXPECT_GE(r.settle_bound, 4.0 * (1 - 1e-6));
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u01(0, 1);
  double sampled = 0;
  for (int k = 0; k < 20000; ++k) {
    Vector x(n);
    for (int i = 0; i < n; ++i) x(i) = lo(i) + (hi(i) - lo(i)) * u01(gen);
    sampled = std::max(sampled, V(Vector(f.T * x)));
  }
  EXPECT_LE(sampled, vmax);
  EXPECT_GT(sampled, 0.9 * vmax);
  // max |aᵀz| over {V ≤ V_max} = D_r(V_max){ξᵀPξ ≤ 1}: sampled on the boundary ξ = L⁻ᵀu/|u|.
  const Eigen::LLT<Matrix> llt(r.design.P);
  double part = 0;
  std::normal_distribution<double> g;
  for (int k = 0; k < 20000; ++k) {
    Vector u(n);
    for (int i = 0; i < n; ++i) u(i) = g(gen);
    Vector xi = llt.matrixU().solve(u / u.norm());  // ξᵀPξ = 1
    for (int i = 0; i < n; ++i) xi(i) *= std::pow(vmax, n - i);
    part = std::max(part, std::abs(f.a.dot(xi)));
  }
  const double v = ilf_control_bound(r.design.P, r.design.K);
  EXPECT_LE(part / std::abs(f.beta), r.u_plant * (1 + 1e-12));
  EXPECT_GE(part / std::abs(f.beta), 0.99 * r.u_plant);
  EXPECT_NEAR(r.control_bound, v / std::abs(f.beta) + r.u_plant, 1e-12 * r.control_bound);
  EXPECT_LE(r.control_bound, 50.0);
  for (int i = 0; i < (1 << n); ++i) {
    const LoopRun run = run_loop(r.design, A, b, vertex_of(lo, hi, i), r.settle_bound);
    EXPECT_LE(run.max_u, r.control_bound) << "vertex " << i;
    EXPECT_LE(run.V_end, 0.01 * vmax) << "vertex " << i;
  }
  // U at half the chosen design's bound: the smallest rho meeting T exceeds it (the control
  // bound grows with rho): infeasible, with the plant's bound named.
  s.u_max = 0.5 * r.control_bound;
  try {
    design_spec(s);
    FAIL() << "expected infeasible";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("the a-priori bound on the plant's |u|"),
              std::string::npos)
        << e.what();
  }
  // An uncontrollable pair is refused naming the plant.
  Specification bad = spec(2, 50, 4, Vector::Constant(2, -1), Vector::Constant(2, 1));
  bad.A = Matrix::Identity(2, 2);
  bad.b = Vector::Unit(2, 0);
  EXPECT_THROW(design_spec(bad), InputError);
}

// The certified ultimate bound of the chosen design is certify()'s (the closed form's Δ
// kClosedFormCertificateDelta, no d acting), computed independently here.
TEST(SpecNoise, UltimateBoundIsCertifysForTheChosenDesign) {
  const int n = 3;
  Vector lo(n), hi(n);
  lo << -1, -2, -0.5;
  hi << 1, 2, 0.5;
  Specification s = spec(n, 200, 3, lo, hi);
  const SpecDesign quiet = design_spec(s);
  s.w_sup = 0.01;
  const SpecDesign r = design_spec(s);
  EXPECT_EQ(r.rho, quiet.rho);  // noise without --ultimate does not move the choice
  ASSERT_TRUE(r.noise.has_value());
  EXPECT_TRUE(r.noise->certified) << r.noise->why;
  CertificateOptions o;
  o.chi = 1.1;
  o.Delta = 1e-9;
  const Certificate c = certify(r.design, o);
  ASSERT_TRUE(c.gains);
  const UltimateBound u = certified_ultimate_bound(c, 0.01, 0.0);
  EXPECT_EQ(r.noise->ultimate_x, u.x);
  EXPECT_EQ(r.noise->bound.V, u.V);
  // The bound is linear in w_sup for small noise (ρ_d's term ξ_g s/√α) and V's level set grows
  // as V^n: ten times the noise, at least ten times the bound.
  s.w_sup = 0.1;
  EXPECT_GE(design_spec(s).noise->ultimate_x, 10 * u.x);
}

// The certified bound is not monotone in rho (n = 3, |w| ≤ 0.01: ≈ 2e6 at rho = 0.01, ≈ 6e3 at
// 0.1, ≈ 1e6 at 0.5): --ultimate 5000 is met on a window inside the rho that meet T and U,
// which the scan finds; its lower end binds (a design 0.1 % below misses 5000, computed
// independently), and a rho well above misses it too.
TEST(SpecNoise, UltimateSpecOnAWindowOfRho) {
  const int n = 3;
  Vector lo(n), hi(n);
  lo << -1, -2, -0.5;
  hi << 1, 2, 0.5;
  Specification s = spec(n, 200, 30, lo, hi);
  s.w_sup = 0.01;
  s.ultimate = 5000;
  const SpecDesign r = design_spec(s);
  ASSERT_TRUE(r.noise && r.noise->certified);
  EXPECT_LE(r.noise->ultimate_x, 5000);
  EXPECT_GE(r.noise->ultimate_x, 0.99 * 5000);
  EXPECT_EQ(r.binding, "ultimate");
  EXPECT_LE(r.settle_bound, 30);
  CertificateOptions o;
  o.chi = 1.1;
  o.Delta = 1e-9;
  auto bound_at = [&](double rho) {
    const Certificate c = certify(to_design(design_homogeneous(n, rho)), o);
    return certified_ultimate_bound(c, 0.01, 0.0).x;
  };
  EXPECT_GT(bound_at(r.rho * (1 - 1e-3)), 5000);  // (the SDP's γ are accurate to ~1e-8)
  EXPECT_GT(bound_at(0.01), 5000);
  EXPECT_GT(bound_at(1.0), 5000);
  EXPECT_GT(r.rho, r.rho_settle * 1.5);  // not the end the settling time alone gives
  // Out of reach in the window that meets T = 3 (rho from 0.87 to 2.7): infeasible, by how much.
  s.settle = 3;
  try {
    design_spec(s);
    FAIL() << "expected infeasible";
  } catch (const NumericalError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("> --ultimate 5000 (by"), std::string::npos) << m;
  }
  // --ultimate without noise; a negative noise; chi <= 1.
  Specification bad = s;
  bad.w_sup.reset();
  EXPECT_THROW(design_spec(bad), InputError);
  bad = s;
  bad.w_sup = -1;
  EXPECT_THROW(design_spec(bad), InputError);
  bad = s;
  bad.chi = 1;
  EXPECT_THROW(design_spec(bad), InputError);
}

// A plant under noise: the noise in z is T w (|Tw| ≤ ‖T‖|w|) and the cancellation of aᵀT y
// adds |d| ≤ |Tᵀa||w|, which the closed form's certificate takes as its Δ.
TEST(SpecNoise, PlantNoiseIsCarriedToTheChainCoordinates) {
  const int n = 2;
  Matrix A(n, n);
  A << -1, 2, 0.5, -3;
  Vector b(n);
  b << 1, 1;
  Specification s = spec(n, 100, 3, Vector::Constant(n, -1), Vector::Constant(n, 1));
  s.A = A;
  s.b = b;
  s.w_sup = 1e-3;
  const SpecDesign r = design_spec(s);
  const ChainForm f = chain_form(A, b);
  ASSERT_TRUE(r.noise.has_value());
  const Eigen::JacobiSVD<Matrix> svd(f.T);
  EXPECT_NEAR(r.noise->w_sup_z, svd.singularValues()(0) * 1e-3, 1e-15);
  EXPECT_NEAR(r.noise->d_from_noise, (f.T.transpose() * f.a).norm() * 1e-3, 1e-15);
  EXPECT_GT(r.noise->d_from_noise, 0);
  EXPECT_EQ(r.noise->certificate.Delta, r.noise->d_from_noise);
  if (r.noise->certified) {
    // limsup |x| over the level set {V(Tx) ≤ V_b}: sampled points of its boundary in x lie
    // within the bound.
    const double Vb = r.noise->bound.V;
    const Eigen::LLT<Matrix> llt(r.design.P);
    std::mt19937 gen(3);
    std::normal_distribution<double> g;
    double worst = 0;
    for (int k = 0; k < 5000; ++k) {
      Vector u(n);
      for (int i = 0; i < n; ++i) u(i) = g(gen);
      Vector z = llt.matrixU().solve(u / u.norm());
      for (int i = 0; i < n; ++i) z(i) *= std::pow(Vb, n - i);
      worst = std::max(worst, (f.T_inv * z).norm());
    }
    EXPECT_LE(worst, r.noise->ultimate_x * (1 + 1e-12));
    EXPECT_GE(worst, 0.99 * r.noise->ultimate_x);
  } else {
    EXPECT_FALSE(r.noise->why.empty());
  }
}

// Hard inputs: boxes from 1e-6 to 1e6 (and one near-degenerate side), n = 12; every design
// checked against its claims: the settling bound met and binding, V at the vertices ≥ V on a grid
// and at random points, and (moderate boxes, n ≤ 3) |u| ≤ U on the closed loop from every vertex
// with V settled at the settling bound. Not for the 1e-6 and 1e6 boxes: the ILF law's u is
// homogeneous of degree 0, |u| does not shrink with the box, and the sampled loop (h = 1e-4)
// chatters at |x2| ~ 6e-3 ≫ 1e-6 (the settling claim is the continuous-time one); 1e6 exceeds the
// simulator's divergence limit.
TEST(SpecHard, BoxesFromTinyToHugeAndOrderTwelve) {
  struct Case {
    int n;
    double scale;  // the box [−scale, scale]ⁿ …
    double thin;   // … with the last side scaled by thin
    double U, T;
    bool simulate;
  };
  for (const Case& c : {Case{2, 1e-6, 1, 1e3, 1, false}, Case{2, 1e6, 1, 1e12, 1e3, false},
                        Case{3, 1, 1e-9, 1e3, 3, true}, Case{3, 1e-3, 1, 1e3, 0.2, true},
                        Case{3, 1e4, 1, 1e12, 50, true}}) {
    Vector hi = Vector::Constant(c.n, c.scale);
    hi(c.n - 1) *= c.thin;
    const Vector lo = -hi;
    const Specification s = spec(c.n, c.U, c.T, lo, hi);
    const SpecDesign r = design_spec(s);
    const std::string what = "n = " + std::to_string(c.n) + " scale " + std::to_string(c.scale);
    EXPECT_LE(r.settle_bound, c.T) << what;
    EXPECT_LE(r.control_bound, c.U) << what;
    EXPECT_TRUE(r.binding == "settle" || r.binding == "control" || r.binding == "settle+control")
        << what << " " << r.binding;
    EXPECT_LE(r.vmax.grid_max, r.vmax.V * (1 + 1e-9)) << what;
    const HomogeneousNorm V(r.design.P);
    std::mt19937 gen(11);
    std::uniform_real_distribution<double> u01(0, 1);
    for (int k = 0; k < 2000; ++k) {
      Vector x(c.n);
      for (int i = 0; i < c.n; ++i) x(i) = lo(i) + (hi(i) - lo(i)) * u01(gen);
      EXPECT_LE(V(x), r.vmax.V * (1 + 1e-9)) << what;
    }
    for (int i = 0; c.simulate && i < (1 << c.n); ++i) {
      const Vector x0 = vertex_of(lo, hi, i);
      const LoopRun run = run_loop(r.design, Matrix(), Vector(), x0, r.settle_bound);
      EXPECT_LE(run.max_u, c.U) << what << " vertex " << i;
      EXPECT_LE(run.max_u, r.control_bound * (1 + 1e-9)) << what << " vertex " << i;
      EXPECT_LE(run.V_end, 0.02 * r.vmax.V) << what << " vertex " << i;
    }
  }
  // n = 12: the closed form exists only for small rho (design_homogeneous refuses rho >= 0.5);
  // a box that needs a fast design is infeasible with the range named, a slow one is met.
  const int n = 12;
  Vector hi = Vector::Constant(n, 1e-2);
  const SpecDesign r = design_spec(spec(n, 1e12, 1e4, -hi, hi));
  EXPECT_LE(r.settle_bound, 1e4);
  EXPECT_LT(r.rho, 0.5);
  EXPECT_EQ(r.vmax.grid_points, 4096);  // 2 per axis: the vertices only (2^12 ≤ 20000 < 3^12)
}

// On the LMI's floor (an active U-LMI) max V/rho hovers about T: the rho meeting T = 6.74 lie in
// narrow windows. The smallest found is 68.97 with the points rho0·2^j in the scan (what the
// former doubling search found); 2 points per decade alone gave 7948. Effort means the smallest.
TEST(SpecSearch, LmiFloorWindowBetweenGridPoints) {
  const int n = 4;
  Vector hi(n);
  hi << 1, 0.1, 0.01, 0.001;
  Specification s = spec(n, 11, 6.74, -hi, hi);
  s.Delta = 0.5;
  SpecOptions o;
  o.method = SpecMethod::kLmi;
  const SpecDesign r = design_spec(s, o);
  EXPECT_LE(r.settle_bound, 6.74);
  EXPECT_LE(r.control_bound, 11 * (1 + 1e-8));
  EXPECT_LT(r.rho, 100) << "a feasible rho near 69 exists";
}

}  // namespace
}  // namespace dhosmc

// A small LMI modelling layer on the CSDP solver (libsdp):
//   minimize cᵀy  subject to  F_j(y) = F_j0 + Σ_i y_i F_ji ⪰ m_j I   (or ⪯ −m_j I),
// with y the entries of scalar, symmetric and rectangular matrix variables and F_j affine matrix
// expressions built from them. Every answer is verified independently (eigenvalues of each F_j at
// the returned point, computed with Eigen) before it is accepted.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "dhosmc/model/chain.hpp"

namespace dhosmc::sdp {

/// An affine matrix expression F0 + Σ_i y_i F_i in the problem's variables y.
class Expr {
 public:
  Expr() = default;
  /// A constant expression.
  explicit Expr(const Matrix& constant) : constant_(constant) {}
  static Expr zero(int rows, int cols) { return Expr(Matrix::Zero(rows, cols)); }
  static Expr identity(int n) { return Expr(Matrix::Identity(n, n)); }

  int rows() const { return static_cast<int>(constant_.rows()); }
  int cols() const { return static_cast<int>(constant_.cols()); }
  Expr transpose() const;
  /// F evaluated at y (y holds every variable of the problem).
  Matrix value(const Vector& y) const;

  friend Expr operator+(const Expr& a, const Expr& b);
  friend Expr operator-(const Expr& a, const Expr& b);
  friend Expr operator-(const Expr& a);
  friend Expr operator*(double s, const Expr& a);
  friend Expr operator*(const Matrix& L, const Expr& a);  ///< constant · expression
  friend Expr operator*(const Expr& a, const Matrix& R);  ///< expression · constant

  const Matrix& constant() const { return constant_; }
  /// Variable index → coefficient matrix F_i (only variables that occur).
  const std::map<int, Matrix>& terms() const { return terms_; }

 private:
  friend class Problem;
  friend Expr block(const std::vector<std::vector<Expr>>& rows);
  Matrix constant_;
  std::map<int, Matrix> terms_;
};

Expr operator+(const Expr& a, const Matrix& b);
Expr operator-(const Expr& a, const Matrix& b);

/// Block matrix [[E00, E01, …], [E10, …], …]; sizes must agree (throws std::invalid_argument).
Expr block(const std::vector<std::vector<Expr>>& rows);

enum class Status {
  kSolved,              ///< CSDP 0 (or 3) and verified
  kInfeasible,          ///< CSDP 2 (dual infeasible): the LMIs have no solution
  kUnbounded,           ///< CSDP 1 (primal infeasible), or a free variable with a cost
  kPartialAccuracy,     ///< CSDP 3 and the verification failed
  kIterationLimit,      ///< CSDP 4
  kNumericalTrouble,    ///< CSDP 5–9
  kVerificationFailed,  ///< CSDP 0 but an LMI does not hold at the returned point
  kTimeout,             ///< CSDP did not return within SolverOptions::time_limit_s
};
const char* to_string(Status s);

struct SolverOptions {
  int max_iterations = 100;
  double tolerance = 1e-8;  ///< CSDP's axtol, atytol, objtol
  /// Non-strict constraints (margin 0) must hold to λmin ≥ −verify_tolerance·(1 + ‖F‖∞); strict
  /// ones (margin m > 0) to λmin ≥ max(m/2, 1e4·eps·(1 + ‖F‖∞)) (far above eigenvalue rounding).
  double verify_tolerance = 1e-7;
  /// Limit on the CPU time of the CSDP run (wall-clock backstop: 4× + 1 s). CSDP cannot be
  /// interrupted (its step-shortening loop can run for ever) and keeps static state, so with a
  /// limit > 0 it runs in a child process that sends its answer through a pipe and is killed at
  /// the limit (status kTimeout). 0: in this process, no limit.
  double time_limit_s = 30.0;
};

/// The verified state of one constraint at the returned point.
struct ConstraintReport {
  std::string name;
  double margin = 0;    ///< imposed margin m (F ⪰ mI, or −F ⪰ mI)
  double min_eig = 0;   ///< λmin(F) (or λmin(−F)) at the returned point
  double required = 0;  ///< what verification demanded of min_eig
  bool ok = false;
};

struct Result {
  Status status = Status::kNumericalTrouble;
  int csdp_code = -1;     ///< CSDP's return code, −1 if CSDP was not called
  std::string message;    ///< human-readable status (what failed)
  double objective = 0;   ///< cᵀy + constant at y
  double time_s = 0;      ///< wall time of the CSDP call
  double cpu_time_s = 0;  ///< CPU time of the CSDP child process (0 when run in this process)
  Vector y;               ///< every variable (those in no constraint and no cost: 0)
  std::vector<ConstraintReport> constraints;

  bool ok() const { return status == Status::kSolved; }
  Matrix value(const Expr& e) const { return e.value(y); }
};

class Problem {
 public:
  /// New variables; the returned expressions refer to them.
  Expr scalar(const std::string& name);
  Expr symmetric(int n, const std::string& name);
  Expr matrix(int rows, int cols, const std::string& name);

  /// F ⪰ margin·I. margin > 0 makes the constraint strict (verified to clear margin/2); F must be
  /// square and symmetric (throws std::invalid_argument otherwise).
  void add_psd(const Expr& F, double margin, const std::string& name);
  /// F ⪯ −margin·I.
  void add_nsd(const Expr& F, double margin, const std::string& name);
  /// Minimize the 1×1 expression c (default: feasibility, c = 0).
  void minimize(const Expr& c);

  int num_variables() const { return static_cast<int>(names_.size()); }
  int num_constraints() const { return static_cast<int>(constraints_.size()); }

  /// Solves with CSDP (in a child process under options.time_limit_s, else serialized: CSDP is not
  /// reentrant) and verifies. Never exits the process;
  /// a malformed model (linearly dependent variables) throws std::invalid_argument.
  Result solve(const SolverOptions& options = {}) const;
  /// solve(), then throws NumericalError with the status and the failing constraints unless
  /// status == kSolved.
  Result solve_verified(const SolverOptions& options = {}) const;

 private:
  struct Constraint {
    Expr F;  // F ⪰ margin I (negative-definite constraints stored negated)
    double margin;
    std::string name;
  };
  std::vector<std::string> names_;  // one per scalar variable
  std::vector<Constraint> constraints_;
  Expr objective_ = Expr::zero(1, 1);
};

}  // namespace dhosmc::sdp

#include "dhosmc/design/sdp.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <vector>

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>

#include "dhosmc/error.hpp"

extern "C" {
#include <csdp/declarations.h>
}

namespace dhosmc::sdp {

// ---------------------------------------------------------------- expressions

namespace {

void require_same_size(const Expr& a, const Expr& b, const char* op) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    throw std::invalid_argument(std::string("sdp::Expr ") + op + ": sizes " +
                                std::to_string(a.rows()) + "x" + std::to_string(a.cols()) +
                                " and " + std::to_string(b.rows()) + "x" +
                                std::to_string(b.cols()) + " differ");
}

double min_eig(const Matrix& M) {
  if (M.rows() == 0) return 0.0;
  Eigen::SelfAdjointEigenSolver<Matrix> es(0.5 * (M + M.transpose()), Eigen::EigenvaluesOnly);
  return es.eigenvalues().minCoeff();
}

}  // namespace

Expr Expr::transpose() const {
  Expr r(Matrix(constant_.transpose()));
  for (const auto& [i, F] : terms_) r.terms_[i] = F.transpose();
  return r;
}

Matrix Expr::value(const Vector& y) const {
  Matrix M = constant_;
  for (const auto& [i, F] : terms_) {
    if (i >= y.size()) throw std::invalid_argument("sdp::Expr::value: y is too short");
    M += y(i) * F;
  }
  return M;
}

Expr operator+(const Expr& a, const Expr& b) {
  require_same_size(a, b, "+");
  Expr r = a;
  r.constant_ += b.constant_;
  for (const auto& [i, F] : b.terms_) {
    auto it = r.terms_.find(i);
    if (it == r.terms_.end())
      r.terms_.emplace(i, F);
    else
      it->second += F;
  }
  return r;
}

Expr operator-(const Expr& a) {
  return -1.0 * a;
}
Expr operator-(const Expr& a, const Expr& b) {
  return a + (-b);
}
Expr operator+(const Expr& a, const Matrix& b) {
  return a + Expr(b);
}
Expr operator-(const Expr& a, const Matrix& b) {
  return a + Expr(Matrix(-b));
}

Expr operator*(double s, const Expr& a) {
  Expr r(Matrix(s * a.constant_));
  for (const auto& [i, F] : a.terms_) r.terms_[i] = s * F;
  return r;
}

Expr operator*(const Matrix& L, const Expr& a) {
  if (L.cols() != a.rows()) throw std::invalid_argument("sdp: constant * Expr: inner sizes differ");
  Expr r(Matrix(L * a.constant_));
  for (const auto& [i, F] : a.terms_) r.terms_[i] = L * F;
  return r;
}

Expr operator*(const Expr& a, const Matrix& R) {
  if (a.cols() != R.rows()) throw std::invalid_argument("sdp: Expr * constant: inner sizes differ");
  Expr r(Matrix(a.constant_ * R));
  for (const auto& [i, F] : a.terms_) r.terms_[i] = F * R;
  return r;
}

Expr block(const std::vector<std::vector<Expr>>& rows) {
  if (rows.empty() || rows[0].empty()) throw std::invalid_argument("sdp::block: empty");
  const std::size_t nc = rows[0].size();
  std::vector<int> heights, widths(nc, 0);
  for (const auto& row : rows) {
    if (row.size() != nc) throw std::invalid_argument("sdp::block: ragged block rows");
    heights.push_back(row[0].rows());
  }
  for (std::size_t c = 0; c < nc; ++c) widths[c] = rows[0][c].cols();
  int H = 0, W = 0;
  for (int h : heights) H += h;
  for (int w : widths) W += w;
  Expr r(Matrix::Zero(H, W));
  int r0 = 0;
  for (std::size_t b = 0; b < rows.size(); ++b) {
    int c0 = 0;
    for (std::size_t c = 0; c < nc; ++c) {
      const Expr& e = rows[b][c];
      if (e.rows() != heights[b] || e.cols() != widths[c])
        throw std::invalid_argument("sdp::block: block (" + std::to_string(b) + "," +
                                    std::to_string(c) + ") has a mismatched size");
      r.constant_.block(r0, c0, e.rows(), e.cols()) = e.constant_;
      for (const auto& [i, F] : e.terms_) {
        auto it = r.terms_.find(i);
        if (it == r.terms_.end()) it = r.terms_.emplace(i, Matrix::Zero(H, W)).first;
        it->second.block(r0, c0, e.rows(), e.cols()) += F;
      }
      c0 += widths[c];
    }
    r0 += heights[b];
  }
  return r;
}

// ---------------------------------------------------------------- problem

Expr Problem::scalar(const std::string& name) {
  Expr e = Expr::zero(1, 1);
  e.terms_[num_variables()] = Matrix::Ones(1, 1);
  names_.push_back(name);
  return e;
}

Expr Problem::symmetric(int n, const std::string& name) {
  if (n < 1) throw std::invalid_argument("sdp::Problem::symmetric: size < 1");
  Expr e = Expr::zero(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i <= j; ++i) {
      Matrix F = Matrix::Zero(n, n);
      F(i, j) = F(j, i) = 1.0;
      e.terms_[num_variables()] = F;
      names_.push_back(name + "(" + std::to_string(i) + "," + std::to_string(j) + ")");
    }
  return e;
}

Expr Problem::matrix(int rows, int cols, const std::string& name) {
  if (rows < 1 || cols < 1) throw std::invalid_argument("sdp::Problem::matrix: size < 1");
  Expr e = Expr::zero(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) {
      Matrix F = Matrix::Zero(rows, cols);
      F(i, j) = 1.0;
      e.terms_[num_variables()] = F;
      names_.push_back(name + "(" + std::to_string(i) + "," + std::to_string(j) + ")");
    }
  return e;
}

void Problem::add_psd(const Expr& F, double margin, const std::string& name) {
  if (F.rows() != F.cols() || F.rows() < 1)
    throw std::invalid_argument("sdp constraint " + name + ": not square");
  if (!std::isfinite(margin) || margin < 0)
    throw std::invalid_argument("sdp constraint " + name + ": margin must be finite and >= 0");
  auto asym = [](const Matrix& M) {
    return (M - M.transpose()).cwiseAbs().maxCoeff() > 1e-12 * (1.0 + M.cwiseAbs().maxCoeff());
  };
  Expr S(Matrix(0.5 * (F.constant() + F.constant().transpose())));
  if (asym(F.constant()) || !F.constant().allFinite())
    throw std::invalid_argument("sdp constraint " + name + ": not symmetric or not finite");
  for (const auto& [i, M] : F.terms()) {
    if (asym(M) || !M.allFinite())
      throw std::invalid_argument("sdp constraint " + name + ": not symmetric in variable " +
                                  names_.at(i));
    if (M.cwiseAbs().maxCoeff() > 0) S.terms_[i] = 0.5 * (M + M.transpose());
  }
  constraints_.push_back({S, margin, name});
}

void Problem::add_nsd(const Expr& F, double margin, const std::string& name) {
  add_psd(-F, margin, name);
}

void Problem::minimize(const Expr& c) {
  if (c.rows() != 1 || c.cols() != 1) throw std::invalid_argument("sdp objective must be 1x1");
  objective_ = c;
}

const char* to_string(Status s) {
  switch (s) {
    case Status::kSolved:
      return "solved";
    case Status::kInfeasible:
      return "infeasible";
    case Status::kUnbounded:
      return "unbounded";
    case Status::kPartialAccuracy:
      return "partial accuracy";
    case Status::kIterationLimit:
      return "iteration limit";
    case Status::kNumericalTrouble:
      return "numerical trouble";
    case Status::kVerificationFailed:
      return "verification failed";
    case Status::kTimeout:
      return "time limit";
  }
  return "unknown";
}

// ---------------------------------------------------------------- CSDP interface

namespace {

std::mutex csdp_mutex;  // CSDP keeps static state: one solve at a time

template <class T>
T* alloc(std::size_t count) {
  void* p = std::calloc(count, sizeof(T));
  if (!p) throw std::bad_alloc();
  return static_cast<T*>(p);
}

// Working storage of sdp() (what easy_sdp allocates), freed on scope exit.
struct Workspace {
  int n, k;
  blockmatrix work1{}, work2{}, work3{}, bestx{}, bestz{}, cholxinv{}, cholzinv{}, Zi{}, dZ{}, dX{};
  std::vector<double*> vecs;
  double *besty, *workvec[8], *diagO, *rhs, *dy, *dy1, *Fp, *O;
  sparseblock** byblocks = nullptr;
  constraintmatrix fill{nullptr};

  Workspace(int n, int k, blockmatrix C) : n(n), k(k) {
    alloc_mat(C, &work1);
    alloc_mat(C, &work2);
    alloc_mat(C, &work3);
    alloc_mat_packed(C, &bestx);
    alloc_mat_packed(C, &bestz);
    alloc_mat_packed(C, &cholxinv);
    alloc_mat_packed(C, &cholzinv);
    alloc_mat(C, &Zi);
    alloc_mat(C, &dZ);
    alloc_mat(C, &dX);
    const std::size_t m = static_cast<std::size_t>(std::max(n, k)) + 1;
    besty = vec(k + 1);
    for (double*& w : workvec) w = vec(m);
    diagO = vec(m);
    rhs = vec(k + 1);
    dy = vec(k + 1);
    dy1 = vec(k + 1);
    Fp = vec(k + 1);
    const std::size_t ldam = (k % 2 == 0) ? k + 1 : k;
    O = vec(ldam * ldam);
    byblocks = alloc<sparseblock*>(C.nblocks + 1);
  }
  double* vec(std::size_t count) {
    vecs.push_back(alloc<double>(count));
    return vecs.back();
  }
  ~Workspace() {
    for (blockmatrix* b : {&work1, &work2, &work3, &Zi, &dZ, &dX}) free_mat(*b);
    for (blockmatrix* b : {&bestx, &bestz, &cholxinv, &cholzinv}) free_mat_packed(*b);
    for (double* v : vecs) std::free(v);
    std::free(byblocks);
    for (sparseblock* p = fill.blocks; p != nullptr;) {
      sparseblock* next = p->next;
      std::free(p->entries);
      std::free(p->iindices);
      std::free(p->jindices);
      std::free(p);
      p = next;
    }
  }
};

paramstruc csdp_parameters(const SolverOptions& o) {
  paramstruc p{};
  p.axtol = o.tolerance;
  p.atytol = o.tolerance;
  p.objtol = o.tolerance;
  p.pinftol = 1e8;
  p.dinftol = 1e8;
  p.maxiter = o.max_iterations;
  p.minstepfrac = 0.90;
  p.maxstepfrac = 0.97;
  p.minstepp = 1e-8;
  p.minstepd = 1e-8;
  p.usexzgap = 1;
  p.tweakgap = 0;
  p.affine = 0;
  p.perturbobj = 1;
  p.fastmode = 0;
  return p;
}

constexpr int kChildTimeout = -2, kChildDied = -3;

bool write_all(int fd, const void* data, std::size_t size) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t w = ::write(fd, p, size);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w;
    size -= static_cast<std::size_t>(w);
  }
  return true;
}

// Runs f() (a CSDP solve writing y[1..k]) in a forked child that sends its code and y through a
// pipe; the parent waits at most limit_s seconds, then kills it. On failure returns kChildTimeout
// or kChildDied and says why in `failure`. A child never returns into the caller's code: it ends
// with _exit (no atexit handlers, no flushing of the parent's buffered output).
template <class F>
int run_in_child(F&& f, double* y, int k, double limit_s, std::string& failure, double& cpu_s) {
  int fds[2];
  if (::pipe(fds) != 0) {
    failure = std::string("CSDP child process: pipe failed: ") + std::strerror(errno);
    return kChildDied;
  }
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    failure = std::string("CSDP child process: fork failed: ") + std::strerror(errno);
    return kChildDied;
  }
  if (pid == 0) {
    ::close(fds[0]);
    const int code = f();
    const bool ok = write_all(fds[1], &code, sizeof code) &&
                    write_all(fds[1], y + 1, sizeof(double) * static_cast<std::size_t>(k));
    ::_exit(ok ? 0 : 1);
  }
  ::close(fds[1]);
  std::vector<char> buffer(sizeof(int) + sizeof(double) * static_cast<std::size_t>(k));
  std::size_t got = 0;
  // The limit is on the child's CPU time (wall time on a loaded machine would make the outcome
  // depend on the neighbours), with a wall-clock backstop of 4× + 1 s.
  clockid_t cpu_clock;
  const bool have_cpu_clock = ::clock_getcpuclockid(pid, &cpu_clock) == 0;
  auto child_cpu = [&] {
    timespec ts{};
    if (!have_cpu_clock || ::clock_gettime(cpu_clock, &ts) != 0) return 0.0;
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  };
  const auto wall_deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(4 * limit_s + 1);
  bool timed_out = false;
  while (got < buffer.size()) {
    const double cpu = child_cpu();
    if (cpu >= limit_s || std::chrono::steady_clock::now() >= wall_deadline) {
      timed_out = true;
      break;
    }
    const double left = have_cpu_clock ? limit_s - cpu : limit_s;
    pollfd pfd{fds[0], POLLIN, 0};
    const int ready = ::poll(&pfd, 1, std::clamp(static_cast<int>(std::ceil(left * 1000)), 1, 20));
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) continue;  // re-check the deadline
    const ssize_t r = ::read(fds[0], buffer.data() + got, buffer.size() - got);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) break;  // EOF: the child ended without a full answer
    got += static_cast<std::size_t>(r);
  }
  ::close(fds[0]);
  if (got < buffer.size()) ::kill(pid, SIGKILL);
  cpu_s = child_cpu();
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (timed_out) {
    char text[160];
    std::snprintf(text, sizeof text,
                  "CSDP did not finish within the time limit of %.3g s of CPU time (killed)",
                  limit_s);
    failure = text;
    return kChildTimeout;
  }
  if (got < buffer.size()) {
    failure = WIFSIGNALED(status)
                  ? "CSDP child process died (signal " + std::to_string(WTERMSIG(status)) + ")"
                  : "CSDP child process ended without an answer (exit status " +
                        std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")";
    return kChildDied;
  }
  int code = 0;
  std::memcpy(&code, buffer.data(), sizeof code);
  std::memcpy(y + 1, buffer.data() + sizeof code, sizeof(double) * static_cast<std::size_t>(k));
  return code;
}

}  // namespace

Result Problem::solve(const SolverOptions& options) const {
  const int nv = num_variables();
  Result result;
  result.y = Vector::Zero(nv);

  // Cost vector c and the variables that occur in some constraint.
  Vector cost = Vector::Zero(nv);
  for (const auto& [i, F] : objective_.terms()) cost(i) = F(0, 0);
  std::vector<int> used(nv, 0);
  for (const Constraint& c : constraints_)
    for (const auto& [i, F] : c.F.terms()) used[i] = 1;
  for (int i = 0; i < nv; ++i)
    if (!used[i] && cost(i) != 0.0) {
      result.status = Status::kUnbounded;
      result.message = "variable " + names_[i] + " has a cost but occurs in no constraint";
      return result;
    }
  // Eliminated: variables in no constraint (and without cost) stay 0. CSDP would exit() on them.
  std::vector<int> index(nv, 0);  // 1-based CSDP index, 0 = eliminated
  std::vector<int> vars;
  for (int i = 0; i < nv; ++i)
    if (used[i]) {
      vars.push_back(i);
      index[i] = static_cast<int>(vars.size());
    }
  const int k = static_cast<int>(vars.size());
  if (constraints_.empty()) {
    result.status = Status::kSolved;
    result.message = "no constraints";
    result.objective = objective_.constant()(0, 0);
    return result;
  }

  // Per-block scale (a positive multiple of an LMI is the same LMI): largest coefficient → 1.
  const int nb = num_constraints();
  std::vector<double> scale(nb);
  int total = 0;
  for (int b = 0; b < nb; ++b) {
    const Constraint& c = constraints_[b];
    double s = (c.F.constant() - c.margin * Matrix::Identity(c.F.rows(), c.F.cols()))
                   .cwiseAbs()
                   .maxCoeff();
    for (const auto& [i, F] : c.F.terms()) s = std::max(s, F.cwiseAbs().maxCoeff());
    scale[b] = s > 0 ? 1.0 / s : 1.0;
    total += c.F.rows();
  }

  // CSDP needs linearly independent constraint matrices A_i (else it fails or exits).
  if (k > 0) {
    int positions = 0;
    for (const Constraint& c : constraints_) positions += c.F.rows() * (c.F.rows() + 1) / 2;
    Matrix stack = Matrix::Zero(positions, k);
    int off = 0;
    for (int b = 0; b < nb; ++b) {
      const Constraint& c = constraints_[b];
      const int s = c.F.rows();
      for (const auto& [i, F] : c.F.terms()) {
        int p = off;
        for (int col = 0; col < s; ++col)
          for (int row = 0; row <= col; ++row) stack(p++, index[i] - 1) = scale[b] * F(row, col);
      }
      off += s * (s + 1) / 2;
    }
    Eigen::ColPivHouseholderQR<Matrix> qr(stack);
    qr.setThreshold(1e-12);
    if (qr.rank() < k)
      throw std::invalid_argument("sdp: the variables are linearly dependent in the constraints (" +
                                  std::to_string(k - qr.rank()) + " redundant)");
  }

  // --- Build the CSDP problem: dual form  min aᵀy  s.t.  Σ y_i A_i − C ⪰ 0,
  //     with A_i = blockdiag_b(F_bi) and C = −blockdiag_b(F_b0 − m_b I) (all blocks scaled).
  // One solve at a time (CSDP's static state; a fork while another thread is inside CSDP would
  // copy that state half-updated).
  std::lock_guard<std::mutex> lock(csdp_mutex);
  blockmatrix C;
  C.nblocks = nb;
  C.blocks = alloc<blockrec>(nb + 1);
  for (int b = 0; b < nb; ++b) {
    const Constraint& c = constraints_[b];
    const int s = c.F.rows();
    blockrec& br = C.blocks[b + 1];
    br.blockcategory = MATRIX;
    br.blocksize = s;
    br.data.mat = alloc<double>(static_cast<std::size_t>(s) * s);
    const Matrix F0 = scale[b] * (c.F.constant() - c.margin * Matrix::Identity(s, s));
    for (int j = 1; j <= s; ++j)
      for (int i = 1; i <= s; ++i) br.data.mat[ijtok(i, j, s)] = -F0(i - 1, j - 1);
  }
  double* a = alloc<double>(k + 1);
  for (int v = 0; v < k; ++v) a[v + 1] = cost(vars[v]);
  constraintmatrix* cons = alloc<constraintmatrix>(k + 1);
  for (int v = 0; v < k; ++v) {
    sparseblock** tail = &cons[v + 1].blocks;
    for (int b = 0; b < nb; ++b) {
      const auto it = constraints_[b].F.terms().find(vars[v]);
      if (it == constraints_[b].F.terms().end()) continue;
      const Matrix& F = it->second;
      const int s = static_cast<int>(F.rows());
      int count = 0;
      for (int j = 0; j < s; ++j)
        for (int i = 0; i <= j; ++i) count += F(i, j) != 0.0;
      if (count == 0) continue;
      sparseblock* sb = alloc<sparseblock>(1);
      sb->blocknum = b + 1;
      sb->blocksize = s;
      sb->constraintnum = v + 1;
      sb->numentries = count;
      sb->entries = alloc<double>(count + 1);
      sb->iindices = alloc<int>(count + 1);
      sb->jindices = alloc<int>(count + 1);
      int e = 1;
      for (int j = 0; j < s; ++j)
        for (int i = 0; i <= j; ++i)  // upper triangle, each position once
          if (F(i, j) != 0.0) {
            sb->iindices[e] = i + 1;
            sb->jindices[e] = j + 1;
            sb->entries[e] = scale[b] * F(i, j);
            ++e;
          }
      *tail = sb;
      tail = &sb->next;
    }
  }

  blockmatrix X, Z;
  double* y = nullptr;
  initsoln(total, k, C, a, cons, &X, &y, &Z);
  // The CSDP run proper: fills y[1..k], returns CSDP's code.
  auto run_csdp = [&]() {
    double pobj = 0, dobj = 0;
    Workspace w(total, k, C);
    // Cross links of the constraint blocks (sparse flags, next block of the same number).
    for (int i = 1; i <= k; ++i)
      for (sparseblock* p = cons[i].blocks; p; p = p->next) {
        p->issparse = !(p->numentries > 0.25 * p->blocksize && p->numentries > 15);
        p->nextbyblock = nullptr;
      }
    for (int b = 1; b <= nb; ++b) {
      sparseblock* prev = nullptr;
      for (int i = 1; i <= k; ++i)
        for (sparseblock* p = cons[i].blocks; p; p = p->next)
          if (p->blocknum == b) {
            if (prev)
              prev->nextbyblock = p;
            else
              w.byblocks[b] = p;
            prev = p;
          }
    }
    makefill(k, C, cons, &w.fill, w.work1, 0);
    sort_entries(k, C, cons);
    return ::sdp(total, k, C, a, 0.0, cons, w.byblocks, w.fill, X, y, Z, w.cholxinv, w.cholzinv,
                 &pobj, &dobj, w.work1, w.work2, w.work3, w.workvec[0], w.workvec[1], w.workvec[2],
                 w.workvec[3], w.workvec[4], w.workvec[5], w.workvec[6], w.workvec[7], w.diagO,
                 w.bestx, w.besty, w.bestz, w.Zi, w.O, w.rhs, w.dZ, w.dX, w.dy, w.dy1, w.Fp, 0,
                 csdp_parameters(options));
  };
  int code = -1;
  std::string child_failure;
  const auto t0 = std::chrono::steady_clock::now();
  if (options.time_limit_s > 0)
    code = run_in_child(run_csdp, y, k, options.time_limit_s, child_failure, result.cpu_time_s);
  else
    code = run_csdp();
  result.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (int v = 0; v < k; ++v) result.y(vars[v]) = y[v + 1];
  free_prob(total, k, C, a, cons, X, y, Z);
  result.csdp_code = code;
  if (!child_failure.empty()) {
    result.status = code == kChildTimeout ? Status::kTimeout : Status::kNumericalTrouble;
    result.csdp_code = -1;
    result.message = child_failure;
    return result;
  }

  switch (code) {
    case 0:
      result.status = Status::kSolved;
      break;
    case 1:
      result.status = Status::kUnbounded;
      break;
    case 2:
      result.status = Status::kInfeasible;
      break;
    case 3:
      result.status = Status::kSolved;
      break;  // accepted only if it verifies
    case 4:
      result.status = Status::kIterationLimit;
      break;
    default:
      result.status = Status::kNumericalTrouble;
      break;
  }
  result.objective = objective_.value(result.y)(0, 0);
  if (result.status != Status::kSolved) {
    result.message = std::string("CSDP returned ") + std::to_string(code) + " (" +
                     to_string(result.status) + ")";
    return result;
  }

  // --- Independent verification at the returned point.
  bool all_ok = result.y.allFinite();
  std::string failed;
  for (const Constraint& c : constraints_) {
    ConstraintReport r;
    r.name = c.name;
    r.margin = c.margin;
    const Matrix M = c.F.value(result.y);
    r.min_eig = min_eig(M);
    const double norm = M.cwiseAbs().rowwise().sum().maxCoeff();  // ≥ ‖M‖₂
    const double resolution = options.verify_tolerance * (1.0 + norm);
    if (c.margin > 0) {
      // Strict: must clear half the margin, far above the rounding error of the eigenvalues at
      // the returned point (~n·eps·‖F‖), so that F ≻ 0 holds for the point itself.
      const double rounding = 1e4 * std::numeric_limits<double>::epsilon() * (1.0 + norm);
      r.required = std::max(0.5 * c.margin, rounding);
    } else {
      r.required = -resolution;
    }
    r.ok = std::isfinite(r.min_eig) && r.min_eig >= r.required;
    if (!r.ok) {
      all_ok = false;
      failed += (failed.empty() ? "" : ", ") + c.name + " (min eigenvalue " +
                std::to_string(r.min_eig) + " < required " + std::to_string(r.required) + ")";
    }
    result.constraints.push_back(r);
  }
  if (!all_ok) {
    result.status = code == 3 ? Status::kPartialAccuracy : Status::kVerificationFailed;
    result.message = std::string("CSDP returned ") + std::to_string(code) +
                     " but verification failed: " + failed;
  } else {
    result.message = code == 0 ? "solved" : "solved (CSDP: partial accuracy), verified";
  }
  return result;
}

Result Problem::solve_verified(const SolverOptions& options) const {
  Result r = solve(options);
  if (!r.ok()) throw NumericalError("LMI " + std::string(to_string(r.status)) + ": " + r.message);
  return r;
}

}  // namespace dhosmc::sdp

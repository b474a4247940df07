#include "dhosmc/analysis/tune.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <map>
#include <nlopt.hpp>

#include "dhosmc/error.hpp"

namespace dhosmc {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool inside(const TuneProblem& p, const std::vector<double>& x) {
  for (std::size_t i = 0; i < p.axes.size(); ++i)
    if (!(x[i] >= p.axes[i].lo && x[i] <= p.axes[i].hi)) return false;
  return true;
}

double unit_coordinate(const TuneAxis& a, double v) {
  const double u = a.log ? std::log(v / a.lo) / std::log(a.hi / a.lo) : (v - a.lo) / (a.hi - a.lo);
  return std::clamp(u, 0.0, 1.0);
}

// Better candidate for the best point: feasible before infeasible; then the smaller first
// objective, or the smaller violation; ties keep the earlier one.
bool better(const TuneEvaluation& a, const TuneEvaluation& b, int objective) {
  if (a.feasible != b.feasible) return a.feasible;
  if (a.feasible) return a.metrics[objective] < b.metrics[objective];
  return a.violation < b.violation;
}

}  // namespace

namespace {
double continuous_value(const TuneAxis& a, double u) {
  if (u <= 0) return a.lo;
  if (u >= 1) return a.hi;
  if (a.log) return std::min(a.hi, std::max(a.lo, a.lo * std::pow(a.hi / a.lo, u)));
  return std::min(a.hi, a.lo + u * (a.hi - a.lo));
}
}  // namespace

double axis_value(const TuneAxis& a, double u) {
  const double v = continuous_value(a, u);
  if (!(a.quantum > 0)) return v;
  const double q = a.quantum;
  const double kmin = std::ceil(a.lo / q - 1e-9), kmax = std::floor(a.hi / q + 1e-9);
  return std::clamp(std::round(v / q), kmin, kmax) * q;
}

double aggregate(const std::vector<double>& values, TuneAggregate how) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  for (double v : values)
    if (std::isnan(v)) return v;
  switch (how) {
    case TuneAggregate::kMean: {
      double s = 0;  // in seed order: the same sum whatever the schedule
      for (double v : values) s += v;
      return s / static_cast<double>(values.size());
    }
    case TuneAggregate::kMedian: {
      std::vector<double> v = values;
      std::sort(v.begin(), v.end());
      const std::size_t m = v.size() / 2;
      return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
    }
    case TuneAggregate::kMax:
      return *std::max_element(values.begin(), values.end());
  }
  return std::numeric_limits<double>::quiet_NaN();
}

const char* to_string(TuneStage s) {
  switch (s) {
    case TuneStage::kOriginal:
      return "original";
    case TuneStage::kGlobal:
      return "global";
    case TuneStage::kLocal:
      return "local";
  }
  return "";
}

std::vector<double> halton_point(std::int64_t i, int d) {
  static constexpr int kPrimes[] = {2,  3,  5,  7,  11, 13, 17, 19, 23, 29, 31,
                                    37, 41, 43, 47, 53, 59, 61, 67, 71, 73, 79};
  if (d < 1 || d > static_cast<int>(std::size(kPrimes)))
    throw InputError("tune: " + std::to_string(d) + " parameters; at most " +
                     std::to_string(std::size(kPrimes)) + " can be tuned");
  std::vector<double> u(static_cast<std::size_t>(d));
  for (int k = 0; k < d; ++k) {
    const int b = kPrimes[k];
    double f = 1, r = 0;
    for (std::int64_t n = i; n > 0; n /= b) {
      f /= b;
      r += f * static_cast<double>(n % b);
    }
    u[static_cast<std::size_t>(k)] = r;
  }
  return u;
}

void classify(const TuneProblem& p, TuneEvaluation& e) {
  double v = 0;
  for (const TuneConstraint& c : p.constraints) {
    const double m = e.metrics.at(static_cast<std::size_t>(c.metric));
    if (std::isnan(m)) {
      v = kInf;
      continue;
    }
    const double g = c.upper ? m - c.bound : c.bound - m;
    if (g > 0) v += g / std::max(std::abs(c.bound), 1e-300);
  }
  bool numbers = true;
  for (int o : p.objectives) numbers = numbers && !std::isnan(e.metrics.at(o));
  e.violation = v;
  e.feasible = v == 0 && numbers;
}

std::vector<int> pareto_front(const TuneProblem& p, const std::vector<TuneEvaluation>& ev) {
  std::vector<int> front;
  for (std::size_t i = 0; i < ev.size(); ++i) {
    if (!ev[i].feasible) continue;
    bool dominated = false;
    for (std::size_t j = 0; j < ev.size() && !dominated; ++j) {
      if (j == i || !ev[j].feasible) continue;
      bool le = true, lt = false;
      for (int o : p.objectives) {
        le = le && ev[j].metrics[o] <= ev[i].metrics[o];
        lt = lt || ev[j].metrics[o] < ev[i].metrics[o];
      }
      dominated = le && lt;
    }
    if (!dominated) front.push_back(static_cast<int>(i));
  }
  return front;
}

TuneResult run_tune(const TuneProblem& p, const TuneEvaluator& evaluate) {
  const int d = static_cast<int>(p.axes.size());
  if (d < 1) throw InputError("tune: nothing to vary (give --vary)");
  if (p.objectives.empty()) throw InputError("tune: no objective (give --minimize)");
  for (const TuneAxis& a : p.axes) {
    if (!(a.lo < a.hi) || !std::isfinite(a.lo) || !std::isfinite(a.hi) || (a.log && a.lo <= 0))
      throw InputError("--vary " + a.key +
                       ": the range must be finite with lo < hi (lo > 0 on a "
                       "log axis)");
    if (a.quantum > 0 && std::ceil(a.lo / a.quantum - 1e-9) > std::floor(a.hi / a.quantum + 1e-9))
      throw InputError("--vary " + a.key + ": no multiple of " + std::to_string(a.quantum) +
                       " lies in the range");
  }
  if (!p.original.empty() && p.original.size() != p.axes.size())
    throw InputError("tune: one original value per axis expected");
  const bool with_original = !p.original.empty();
  if (p.evaluations < 1 + (with_original ? 1 : 0))
    throw InputError("--evaluations " + std::to_string(p.evaluations) + ": at least " +
                     std::to_string(1 + (with_original ? 1 : 0)) + " needed");

  TuneResult r;
  std::vector<bool> candidate;
  auto add = [&](std::vector<double> x, std::vector<double> m, TuneStage stage) {
    TuneEvaluation e;
    e.x = std::move(x);
    e.metrics = std::move(m);
    e.stage = stage;
    classify(p, e);
    candidate.push_back(stage != TuneStage::kOriginal || inside(p, e.x));
    r.evaluations.push_back(std::move(e));
  };
  auto run_batch = [&](const std::vector<std::vector<double>>& xs, TuneStage stage) {
    auto ms = evaluate(xs);
    if (ms.size() != xs.size()) throw std::logic_error("tune: the evaluator lost points");
    for (std::size_t i = 0; i < xs.size(); ++i) add(xs[i], std::move(ms[i]), stage);
  };

  if (with_original) run_batch({p.original}, TuneStage::kOriginal);
  const int left = p.evaluations - static_cast<int>(r.evaluations.size());
  const int global = std::clamp(p.global > 0 ? p.global : (left + 1) / 2, 1, left);
  {
    std::vector<std::vector<double>> xs;
    for (int i = 1; i <= global; ++i) {
      const auto u = halton_point(i, d);
      std::vector<double> x(static_cast<std::size_t>(d));
      for (int k = 0; k < d; ++k) x[k] = axis_value(p.axes[k], u[k]);
      xs.push_back(std::move(x));
    }
    run_batch(xs, TuneStage::kGlobal);
  }

  auto best_index = [&] {
    int b = -1;
    for (std::size_t i = 0; i < r.evaluations.size(); ++i)
      if (candidate[i] && (b < 0 || better(r.evaluations[i], r.evaluations[b], p.objectives[0])))
        b = static_cast<int>(i);
    return b;
  };

  const int local = p.evaluations - static_cast<int>(r.evaluations.size());
  r.local_algorithm = p.constraints.empty() && d >= 2 ? "BOBYQA" : "COBYLA";
  if (local <= 0) {
    r.local_result = "no budget left";
  } else {
    const int start = best_index();
    std::vector<double> u0(static_cast<std::size_t>(d));
    for (int k = 0; k < d; ++k) u0[k] = unit_coordinate(p.axes[k], r.evaluations[start].x[k]);
    // Each distinct x is evaluated once: COBYLA asks for the objective and the constraints at
    // the same point, and a search may revisit one.
    std::map<std::vector<double>, std::size_t> memo;
    for (std::size_t i = 0; i < r.evaluations.size(); ++i) memo.emplace(r.evaluations[i].x, i);
    std::exception_ptr failure;
    auto evaluation_at = [&](const std::vector<double>& u) -> const TuneEvaluation& {
      std::vector<double> x(static_cast<std::size_t>(d));
      for (int k = 0; k < d; ++k) x[k] = axis_value(p.axes[k], u[k]);
      auto it = memo.find(x);
      if (it == memo.end()) {
        if (static_cast<int>(r.evaluations.size()) >= p.evaluations) throw nlopt::forced_stop();
        try {
          run_batch({x}, TuneStage::kLocal);
        } catch (...) {
          failure = std::current_exception();
          throw nlopt::forced_stop();
        }
        it = memo.emplace(x, r.evaluations.size() - 1).first;
      }
      return r.evaluations[it->second];
    };
    // A non-number objective (a diverged seed) as a finite value worse than any seen: the local
    // models need numbers.
    auto objective_of = [&](const TuneEvaluation& e) {
      const double v = e.metrics[p.objectives[0]];
      if (std::isfinite(v)) return v;
      double lo = kInf, hi = -kInf;
      for (const auto& f : r.evaluations) {
        const double w = f.metrics[p.objectives[0]];
        if (std::isfinite(w)) lo = std::min(lo, w), hi = std::max(hi, w);
      }
      return hi >= lo ? hi + (hi - lo) + 1 : 1e300;
    };
    // A constraint that is not a number there (a NaN metric, a settling time of +∞: never
    // settled) likewise, as a finite value worse than any seen for it (COBYLA's linear models
    // overflow on ±∞ or 1e300); −∞ on the side that meets it as met.
    auto constraint_of = [&](const TuneEvaluation& e, std::size_t c) {
      const TuneConstraint& k = p.constraints[c];
      auto g_of = [&](const TuneEvaluation& f) {
        const double m = f.metrics[k.metric];
        return (k.upper ? m - k.bound : k.bound - m) / std::max(std::abs(k.bound), 1e-300);
      };
      const double g = g_of(e);
      if (std::isfinite(g)) return g;
      if (g < 0) return -1.0;
      double hi = 0;
      for (const auto& f : r.evaluations)
        if (const double v = g_of(f); std::isfinite(v)) hi = std::max(hi, v);
      return 2 * hi + 1;
    };
    nlopt::opt opt(r.local_algorithm == "BOBYQA" ? nlopt::LN_BOBYQA : nlopt::LN_COBYLA,
                   static_cast<unsigned>(d));
    opt.set_lower_bounds(std::vector<double>(static_cast<std::size_t>(d), 0.0));
    opt.set_upper_bounds(std::vector<double>(static_cast<std::size_t>(d), 1.0));
    opt.set_maxeval(local);
    opt.set_xtol_abs(1e-6);
    // The trust region starts at about the spacing of the global design.
    const double step = std::min(0.25, 0.5 * std::pow(static_cast<double>(global), -1.0 / d));
    std::vector<double> dx(static_cast<std::size_t>(d), step);
    for (int k = 0; k < d; ++k)  // inside the box on both sides where possible
      dx[k] = std::max(1e-3, std::min(step, std::max(u0[k], 1 - u0[k])));
    opt.set_initial_step(dx);
    struct Ctx {
      decltype(evaluation_at)* at;
      decltype(objective_of)* objective;
      decltype(constraint_of)* constraint;
      std::size_t c;
    };
    Ctx ctx{&evaluation_at, &objective_of, &constraint_of, 0};
    opt.set_min_objective(
        [](unsigned n, const double* u, double*, void* data) {
          auto* c = static_cast<Ctx*>(data);
          return (*c->objective)((*c->at)(std::vector<double>(u, u + n)));
        },
        &ctx);
    std::vector<Ctx> cctx;
    for (std::size_t c = 0; c < p.constraints.size(); ++c)
      cctx.push_back({&evaluation_at, &objective_of, &constraint_of, c});
    for (auto& c : cctx)
      opt.add_inequality_constraint(
          [](unsigned n, const double* u, double*, void* data) {
            auto* c = static_cast<Ctx*>(data);
            return (*c->constraint)((*c->at)(std::vector<double>(u, u + n)), c->c);
          },
          &c, 0.0);
    double f = 0;
    try {
      const auto code = opt.optimize(u0, f);
      r.local_result = code == nlopt::MAXEVAL_REACHED ? "budget spent"
                       : code == nlopt::XTOL_REACHED  ? "converged (step 1e-6 of the box)"
                                                      : "NLopt code " + std::to_string(code);
    } catch (const nlopt::forced_stop&) {
      if (failure) std::rethrow_exception(failure);
      r.local_result = "budget spent";
    } catch (const nlopt::roundoff_limited&) {
      r.local_result = "stopped: roundoff limited";
    }
  }
  const int b = best_index();
  if (b >= 0 && r.evaluations[b].feasible)
    r.best = b;
  else
    r.best_violation = b;
  return r;
}

}  // namespace dhosmc

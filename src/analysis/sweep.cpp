#include "dhosmc/analysis/sweep.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <system_error>
#include <thread>
#include <utility>

#include "dhosmc/analysis/run_scenario.hpp"
#include "dhosmc/control/factory.hpp"
#include "dhosmc/detail/fault_injection.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/sim/simulator.hpp"

namespace dhosmc {
std::uint64_t run_seed(std::uint64_t base_seed, int seed_index) {
  // SplitMix64 finalizer over the base seed mixed with the index.
  std::uint64_t z =
      base_seed + 0x9E3779B97F4A7C15ull * (static_cast<std::uint64_t>(seed_index) + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

SweepRun SweepWorker::start(const std::vector<SweepPoint>& points, int seeds, std::int64_t index,
                            Slot& slot) const {
  SweepRun r;
  r.index = index;
  r.point = static_cast<int>(index / seeds);
  r.seed_index = static_cast<int>(index % seeds);
  const SweepPoint& p = points.at(static_cast<std::size_t>(r.point));
  r.seed = run_seed(p.scenario.simulation.seed, r.seed_index);
  if (r.point != slot.point) {
    slot.signals = std::make_unique<SignalGenerator>(p.scenario.signals, p.scenario.order, r.seed);
    // d and δ are the same for every seed of a point: evaluated once, replayed (≤ 32 MiB).
    const std::int64_t calls = disturbance_calls(p.scenario.simulation);
    const auto width =
        static_cast<std::int64_t>(p.scenario.order + 2 + p.scenario.signals.let.size());
    if (calls * width <= (std::int64_t{1} << 22))
      slot.signals->record_deterministic(static_cast<std::size_t>(calls));
    slot.controllers.clear();
    for (const auto& c : p.scenario.controllers)
      slot.controllers.push_back(make_controller(c, p.scenario.simulation.step, p.scenario.order));
    slot.loops.clear();
    for (auto& c : slot.controllers) slot.loops.push_back(c.get());
    slot.point = r.point;
  }
  slot.signals->reseed(r.seed);
  return r;
}

SweepRun SweepWorker::run(const std::vector<SweepPoint>& points, int seeds, std::int64_t index) {
  SweepRun r = start(points, seeds, index, slots_[0]);
  const SweepPoint& p = points[static_cast<std::size_t>(r.point)];
  SimulationSpec spec = p.scenario.simulation;
  spec.seed = r.seed;
  Simulator sim(spec, p.scenario.x0, *slots_[0].signals, slots_[0].loops, p.scenario.plant,
                p.scenario.hardware());  // resets them
  MetricsSink obs(p.scenario, p.metrics);
  r.status = sim.run(obs);
  r.metrics = obs.metrics();
  return r;
}

std::pair<SweepRun, SweepRun> SweepWorker::run_pair(const std::vector<SweepPoint>& points,
                                                    int seeds, std::int64_t a, std::int64_t b) {
  SweepRun ra = start(points, seeds, a, slots_[0]), rb = start(points, seeds, b, slots_[1]);
  if (ra.point != rb.point) throw InputError("run_pair: runs of different points");
  const SweepPoint& p = points[static_cast<std::size_t>(ra.point)];
  SimulationSpec sa = p.scenario.simulation, sb = sa;
  sa.seed = ra.seed;
  sb.seed = rb.seed;
  Simulator sim_a(sa, p.scenario.x0, *slots_[0].signals, slots_[0].loops, p.scenario.plant,
                  p.scenario.hardware());
  Simulator sim_b(sb, p.scenario.x0, *slots_[1].signals, slots_[1].loops, p.scenario.plant,
                  p.scenario.hardware());
  MetricsSink obs_a(p.scenario, p.metrics), obs_b(p.scenario, p.metrics);
  jobs_.reserve(slots_[0].loops.size() + slots_[1].loops.size());
  while (step_lockstep(sim_a, obs_a, sim_b, obs_b, jobs_)) {
  }
  ra.status = sim_a.status();
  rb.status = sim_b.status();
  ra.metrics = obs_a.metrics();
  rb.metrics = obs_b.metrics();
  return {std::move(ra), std::move(rb)};
}

namespace {

// The pool of run_sweep: every task simulated, all controllers of a point in one Simulator.
void run_pool(const std::vector<SweepPoint>& points, int seeds,
              const std::vector<std::int64_t>& tasks, int threads, const std::atomic<bool>& stop,
              const std::function<void(SweepRun&&)>& on_run, const std::function<void()>& idle,
              double idle_seconds) {
  // Finished runs reach on_run (the table) in batches, at most kCollect after they finish.
  constexpr std::size_t kBatch = 64;
  constexpr auto kCollect = std::chrono::duration<double>(0.02);
  std::mutex mu;
  std::condition_variable cv;
  std::deque<SweepRun> done;
  std::exception_ptr error;
  std::atomic<std::size_t> next{0};
  const int wanted = std::max(1, threads);
  if (wanted > kMaxSweepThreads)
    throw InputError("threads = " + std::to_string(wanted) + " exceeds the limit of " +
                     std::to_string(kMaxSweepThreads));
  int running = 0;
  {
    std::vector<std::jthread> pool;
    for (int i = 0; i < wanted; ++i) {
      {
        std::lock_guard lock(mu);
        ++running;
      }
      try {
        if (const int e = fault_errno("thread"))
          throw std::system_error(e, std::generic_category());
        pool.emplace_back([&] {
          SweepWorker worker;
          std::int64_t current = -1;
          try {
            auto finished = [&](SweepRun&& r) {
              std::lock_guard lock(mu);
              done.push_back(std::move(r));
              // Wake the collector for batches only: a wake-up per run costs a futex round trip.
              if (done.size() == kBatch) cv.notify_one();
            };
            // Two runs at a time, in lockstep when they share a point (SweepWorker::run_pair).
            for (std::size_t k; !stop && (k = next.fetch_add(2)) < tasks.size();) {
              current = tasks[k];
              if (k + 1 < tasks.size() && tasks[k] / seeds == tasks[k + 1] / seeds) {
                auto [a, b] = worker.run_pair(points, seeds, tasks[k], tasks[k + 1]);
                finished(std::move(a));
                finished(std::move(b));
              } else {
                finished(worker.run(points, seeds, tasks[k]));
                current = k + 1 < tasks.size() ? tasks[k + 1] : current;
                if (k + 1 < tasks.size() && !stop)
                  finished(worker.run(points, seeds, tasks[k + 1]));
              }
            }
          } catch (const InputError& e) {  // δ_n ≠ 0 at a time the checks missed
            std::lock_guard lock(mu);
            if (!error)
              error = std::make_exception_ptr(
                  SweepInputError(e.what(), current, static_cast<int>(current / seeds)));
            next = tasks.size();  // the others stop too
          } catch (...) {
            std::lock_guard lock(mu);
            if (!error) error = std::current_exception();
            next = tasks.size();
          }
          std::lock_guard lock(mu);
          --running;
          cv.notify_one();
        });
      } catch (const std::system_error& e) {
        // The system refuses more threads: the started ones finish their runs, then the error.
        std::lock_guard lock(mu);
        --running;
        if (!error)
          error = std::make_exception_ptr(InputError(
              "cannot start thread " + std::to_string(i + 1) + " of " + std::to_string(wanted) +
              " (" + e.code().message() + "); use fewer threads"));
        next = tasks.size();
        break;
      }
    }
    const auto period = std::chrono::duration<double>(idle_seconds);
    auto last_idle = std::chrono::steady_clock::now();
    for (;;) {
      std::deque<SweepRun> batch;
      bool finished;
      {
        std::unique_lock lock(mu);
        cv.wait_for(lock, std::min(period, kCollect),
                    [&] { return done.size() >= kBatch || running == 0; });
        batch.swap(done);
        finished = running == 0;
      }
      for (SweepRun& r : batch) on_run(std::move(r));
      const auto now = std::chrono::steady_clock::now();
      if (now - last_idle >= period || finished) {
        idle();
        last_idle = now;
      }
      if (finished) break;
    }
  }
  if (error) std::rethrow_exception(error);
}

// The points with the controllers of `keep` (flag == want) only.
std::vector<SweepPoint> with_controllers(std::vector<SweepPoint> points,
                                         const std::vector<char>& keep, char want) {
  for (SweepPoint& p : points) {
    std::vector<ControllerSpec> kept;
    for (std::size_t c = 0; c < p.scenario.controllers.size(); ++c)
      if ((keep[c] != 0) == (want != 0)) kept.push_back(std::move(p.scenario.controllers[c]));
    p.scenario.controllers = std::move(kept);
  }
  return points;
}

}  // namespace

void run_sweep(const std::vector<SweepPoint>& points, int seeds,
               const std::vector<std::int64_t>& tasks, int threads, const std::atomic<bool>& stop,
               const std::function<void(SweepRun&&)>& on_run, const std::function<void()>& idle,
               double idle_seconds, const std::vector<char>& shared) {
  const std::size_t C = points.empty() ? 0 : points.front().scenario.controllers.size();
  const auto n_shared = static_cast<std::size_t>(
      std::count_if(shared.begin(), shared.end(), [](char f) { return f != 0; }));
  if (points.size() < 2 || shared.size() != C || n_shared == 0 || n_shared == C)
    return run_pool(points, seeds, tasks, threads, stop, on_run, idle, idle_seconds);
  // The shared controllers at point 0, once per seed index the tasks need: a loop's run depends
  // only on its controller, x0, the signals and the seed, never on the other loops.
  std::vector<char> needed(static_cast<std::size_t>(seeds), 0);
  for (const std::int64_t t : tasks) needed[static_cast<std::size_t>(t % seeds)] = 1;
  std::vector<std::int64_t> once_tasks;
  for (int s = 0; s < seeds; ++s)
    if (needed[static_cast<std::size_t>(s)]) once_tasks.push_back(s);
  const std::vector<SweepPoint> once = with_controllers({points.front()}, shared, 1);
  std::vector<SweepRun> cache(static_cast<std::size_t>(seeds));
  std::vector<char> cached(static_cast<std::size_t>(seeds), 0);
  run_pool(
      once, seeds, once_tasks, threads, stop,
      [&](SweepRun&& r) {
        const auto s = static_cast<std::size_t>(r.seed_index);
        cache[s] = std::move(r);
        cached[s] = 1;
      },
      idle, idle_seconds);
  // The others at every point; each run completed with the shared rows of its seed.
  std::vector<std::int64_t> rest;
  for (const std::int64_t t : tasks)
    if (cached[static_cast<std::size_t>(t % seeds)]) rest.push_back(t);  // all, unless stopped
  const std::vector<SweepPoint> touched = with_controllers(points, shared, 0);
  run_pool(
      touched, seeds, rest, threads, stop,
      [&](SweepRun&& r) {
        const SweepRun& o = cache[static_cast<std::size_t>(r.seed_index)];
        SweepRun full;
        full.index = r.index;
        full.point = r.point;
        full.seed_index = r.seed_index;
        full.seed = r.seed;
        full.metrics.reserve(C);
        full.status.reserve(C);
        for (std::size_t c = 0, i = 0, j = 0; c < C; ++c) {
          const bool from_once = shared[c] != 0;
          const SweepRun& src = from_once ? o : r;
          const std::size_t k = from_once ? i++ : j++;
          full.metrics.push_back(src.metrics[k]);
          full.status.push_back(src.status[k]);
        }
        on_run(std::move(full));
      },
      idle, idle_seconds);
}

Spread spread(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return std::isnan(x); }), v.end());
  const double nan = RunMetrics::kNaN;
  if (v.empty()) return {nan, nan, nan, 0};
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  const double median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  return {v.front(), median, v.back(), n};
}

std::vector<std::string> metric_names(int n) {
  std::vector<std::string> names{"final_norm", "ultimate_bound", "settle_time", "max_abs_u",
                                 "u_l1",       "u_l2",           "chattering",  "rms_u_plus_d",
                                 "hf_share",   "exp_rate",       "exp_r2",      "hyperexp_rate",
                                 "hyperexp_r2"};
  for (int i = 1; i <= n; ++i) names.push_back("ultimate_x" + std::to_string(i));
  return names;
}

std::vector<double> metric_values(const RunMetrics& m) {
  std::vector<double> v{m.final_norm, m.ultimate_bound, m.settle_time,  m.max_abs_u, m.u_l1,
                        m.u_l2,       m.chattering,     m.rms_u_plus_d, m.hf_share,  m.exp_rate,
                        m.exp_r2,     m.hyperexp_rate,  m.hyperexp_r2};
  for (Eigen::Index i = 0; i < m.ultimate.size(); ++i) v.push_back(m.ultimate[i]);
  return v;
}

}  // namespace dhosmc

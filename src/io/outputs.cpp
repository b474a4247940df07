#include "dhosmc/io/outputs.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <system_error>

#include "dhosmc/io/files.hpp"

namespace dhosmc {
namespace {

constexpr std::size_t kFileBuffer = 1 << 20;
constexpr std::size_t kField = 32;            // %.17g needs at most 24 characters
constexpr std::uint64_t kMaxFieldBytes = 25;  // 24 and a separator: the projection's bound

inline char* put(char* p, double v) {
  // %.17g: shortest text that strtod maps back to v exactly.
  return std::to_chars(p, p + kField, v, std::chars_format::general, 17).ptr;
}

}  // namespace

OutputWriter::OutputWriter(const std::filesystem::path& dir, const Scenario& s, int every)
    : n_(s.order), every_(every < 1 ? 1 : every), reference_(!s.reference.r.empty()) {
  streams_.resize(s.controllers.size());
  for (std::size_t i = 0; i < s.controllers.size(); ++i) {
    Stream& st = streams_[i];
    st.path = dir / (s.controllers[i].name + ".csv");
    st.fd = ::open(st.path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (st.fd < 0) throw io_error("create", st.path, errno);
    st.buffer.resize(kFileBuffer);
    std::string header = "t";
    for (int j = 1; j <= n_; ++j) header += ",x" + std::to_string(j);
    for (int j = 1; j <= n_; ++j) header += ",y" + std::to_string(j);
    header += ",u,d,V,Psi";
    if (s.controllers[i].observer.kind != ObserverKind::kNone)  // output feedback: the estimates x̂
      for (int j = 1; j <= n_; ++j) header += ",xhat" + std::to_string(j);
    if (reference_)  // tracking: x_ref, so that e = x − x_ref can be read and drawn
      for (int j = 1; j <= n_; ++j) header += ",xref" + std::to_string(j);
    header += "\n";
    st.estimates = s.controllers[i].observer.kind != ObserverKind::kNone;
    put_row(st, header.data(), header.size());
  }
  count_.assign(s.controllers.size(), 0);
  row_.resize(static_cast<std::size_t>(4 * n_ + 5) * (kField + 1) + 1);
}

OutputWriter::~OutputWriter() {
  for (Stream& st : streams_)
    if (st.fd >= 0) ::close(st.fd);
}

void OutputWriter::flush(Stream& st) {
  write_all(st.fd, st.buffer.data(), st.used, st.path);
  st.used = 0;
}

void OutputWriter::put_row(Stream& st, const char* data, std::size_t size) {
  if (st.used + size > st.buffer.size()) flush(st);
  if (size > st.buffer.size()) {
    write_all(st.fd, data, size, st.path);
    return;
  }
  std::memcpy(st.buffer.data() + st.used, data, size);
  st.used += size;
}

void OutputWriter::on_sample(int loop, const Sample& s) {
  if (count_[loop]++ % every_ != 0) return;
  char* p = row_.data();
  p = put(p, s.t);
  for (int i = 0; i < n_; ++i) *p++ = ',', p = put(p, s.x[i]);
  for (int i = 0; i < n_; ++i) *p++ = ',', p = put(p, s.y[i]);
  for (double v : {s.u, s.d, s.V, s.psi}) *p++ = ',', p = put(p, v);
  if (streams_[loop].estimates)
    for (int i = 0; i < n_; ++i)
      *p++ = ',', p = put(p, s.xhat ? (*s.xhat)[i] : std::numeric_limits<double>::quiet_NaN());
  if (reference_)
    for (int i = 0; i < n_; ++i)
      *p++ = ',', p = put(p, s.x_ref ? (*s.x_ref)[i] : std::numeric_limits<double>::quiet_NaN());
  *p++ = '\n';
  put_row(streams_[loop], row_.data(), static_cast<std::size_t>(p - row_.data()));
}

void OutputWriter::close() {
  for (Stream& st : streams_) {
    if (st.fd < 0) continue;
    flush(st);
    sync_fd(st.fd, st.path);
    const int r = ::close(st.fd);
    st.fd = -1;
    if (r != 0) throw io_error("write", st.path, errno);
  }
}

std::filesystem::path OutputWriter::csv_path(int loop) const {
  return streams_[loop].path;
}

std::uint64_t projected_csv_bytes(const Scenario& s, int every) {
  const auto rows = static_cast<std::uint64_t>(step_count(s.simulation) / std::max(1, every) + 1);
  std::uint64_t bytes = 0;
  for (const auto& c : s.controllers) {
    const std::uint64_t columns = 2 * s.order + 5 +
                                  (c.observer.kind == ObserverKind::kNone ? 0 : s.order) +
                                  (s.reference.r.empty() ? 0 : s.order);
    bytes += rows * columns * kMaxFieldBytes;
  }
  return bytes;
}

SignalSplitSink::SignalSplitSink(const Scenario& s, Observer* next) : next_(next) {
  splits_.assign(s.controllers.size(), SignalSplit{});
  for (SignalSplit& sp : splits_) sp.mismatched.assign(std::max(0, s.order - 1), 0.0);
}

void SignalSplitSink::on_sample(int loop, const Sample& s) {
  if (s.delta_chain) {
    SignalSplit& sp = splits_[loop];
    const StateVector& dz = *s.delta_chain;
    const int n = static_cast<int>(dz.size());
    // std::max keeps a NaN out (a NaN sample diverges the loop and is in no metric either).
    sp.beta_d = std::max(sp.beta_d, std::abs(s.beta_d));
    sp.matched_delta = std::max(sp.matched_delta, std::abs(dz[n - 1]));
    for (int i = 0; i + 1 < n; ++i) sp.mismatched[i] = std::max(sp.mismatched[i], std::abs(dz[i]));
    ++sp.samples;
  }
  if (next_) next_->on_sample(loop, s);
}

std::string signal_split_text(const Scenario& s, const std::vector<SignalSplit>& splits) {
  std::string out;
  char line[256];
  for (std::size_t i = 0; i < splits.size() && i < s.controllers.size(); ++i) {
    const SignalSplit& sp = splits[i];
    if (sp.samples == 0) continue;
    if (out.empty())
      out +=
          "signals in chain coordinates z = T x, sup over the samples: matched |beta d| and "
          "|(T delta)_n| (act as d), mismatched |(T delta)_i|, i < n (Theorem 3's delta)\n";
    std::snprintf(line, sizeof line, "%-16s matched %.4g + %.4g, mismatched [",
                  s.controllers[i].name.c_str(), sp.beta_d, sp.matched_delta);
    out += line;
    for (std::size_t k = 0; k < sp.mismatched.size(); ++k) {
      std::snprintf(line, sizeof line, "%s%.4g", k ? ", " : "", sp.mismatched[k]);
      out += line;
    }
    out += "]\n";
  }
  return out;
}

MetricsOptions metrics_options(const ScenarioFile& f) {
  const double dwell = std::isnan(f.output.settle_dwell) ? 0.1 * f.scenario.simulation.duration
                                                         : f.output.settle_dwell;
  return MetricsOptions{f.output.settle_radius, f.output.hf_cutoff, f.scenario.simulation.step,
                        dwell};
}

void write_metrics_json(const std::filesystem::path& file, const Scenario& s,
                        const std::vector<RunMetrics>& metrics,
                        const std::vector<LoopStatus>& status,
                        const std::vector<SignalSplit>* splits) {
  using nlohmann::ordered_json;
  ordered_json j;
  j["seed"] = s.simulation.seed;
  j["step"] = s.simulation.step;
  j["duration"] = s.simulation.duration;
  if (!s.reference.r.empty()) j["of"] = kTrackingErrorText;  // the state metrics
  ordered_json controllers = ordered_json::object();
  for (std::size_t i = 0; i < s.controllers.size(); ++i) {
    const RunMetrics& m = metrics[i];
    ordered_json c;
    c["kind"] = kind_name(s.controllers[i]);
    c["final_norm"] = m.final_norm;
    c["max_abs_u"] = m.max_abs_u;
    c["chattering"] = m.chattering;
    c["rms_u_plus_d"] = m.rms_u_plus_d;
    c["ultimate"] = std::vector<double>(m.ultimate.data(), m.ultimate.data() + m.ultimate.size());
    c["ultimate_bound"] = m.ultimate_bound;
    c["settle_time"] = m.settle_time;  // null (not settled) when infinite
    c["u_l1"] = m.u_l1;
    c["u_l2"] = m.u_l2;
    c["u_linf"] = m.max_abs_u;
    c["hf_share"] = m.hf_share;
    c["exp_rate"] = m.exp_rate;
    c["exp_r2"] = m.exp_r2;
    c["hyperexp_rate"] = m.hyperexp_rate;
    c["hyperexp_r2"] = m.hyperexp_r2;
    c["samples"] = m.samples;
    if (!std::isnan(m.saturation_share)) c["saturation_share"] = m.saturation_share;
    c["diverged"] = status[i].diverged;
    if (status[i].diverged) {
      c["diverged_at"] = status[i].time;
      c["reason"] = status[i].reason;
    }
    if (splits && i < splits->size() && (*splits)[i].samples > 0) {
      const SignalSplit& sp = (*splits)[i];
      ordered_json split;
      split["coordinates"] = "z = T x";
      split["matched_beta_d"] = sp.beta_d;
      split["matched_T_delta_n"] = sp.matched_delta;
      split["mismatched_T_delta"] = sp.mismatched;
      split["samples"] = sp.samples;
      c["signal_split"] = std::move(split);
    }
    controllers[s.controllers[i].name] = std::move(c);
  }
  j["controllers"] = std::move(controllers);
  write_file_synced(file, j.dump(2) + "\n");
}

std::string metrics_table(const Scenario& s, const std::vector<RunMetrics>& metrics,
                          const std::vector<LoopStatus>& status) {
  std::string out;
  char line[256];
  const bool tracking = !s.reference.r.empty();
  if (tracking) out += std::string("state metrics of the ") + kTrackingErrorText + "\n";
  std::snprintf(line, sizeof line, "%-16s %-14s %12s %12s %12s %12s  %s\n", "controller", "kind",
                tracking ? "|e(T)|" : "|x(T)|", "max|u|", "chattering", "rms(u+d)", "status");
  out += line;
  for (std::size_t i = 0; i < s.controllers.size(); ++i) {
    const RunMetrics& m = metrics[i];
    char st[64] = "ok";
    if (status[i].diverged) std::snprintf(st, sizeof st, "diverged at t = %.6g", status[i].time);
    std::snprintf(line, sizeof line, "%-16s %-14s %12.4g %12.4g %12.4g %12.4g  %s\n",
                  s.controllers[i].name.c_str(), kind_name(s.controllers[i]).c_str(), m.final_norm,
                  m.max_abs_u, m.chattering, m.rms_u_plus_d, st);
    out += line;
  }
  return out;
}

}  // namespace dhosmc

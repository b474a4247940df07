// Internal: the fault-injection hook of the crash-consistency tests, used by every layer that
// writes or starts threads (header-only, so that it sits below them all).
#pragma once

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <string>
#include <utility>

namespace dhosmc {

/// Fault injection for tests: with DHOSMC_FAULT_AT=<boundary>[#n]:<ERRNO> (ERRNO one of ENOSPC,
/// EIO, EDQUOT, EFBIG, EAGAIN), the n-th time (default 1) `boundary` is reached this returns that
/// errno (else 0); the caller fails as if the system call had. Boundaries: "write" (each write(2)
/// of an output file), "fsync", "rename", "mat" (the MAT file), "thread" (each thread started).
inline int fault_errno(const char* boundary) {
  struct Target {
    std::string boundary;
    long n = 1;
    int err = 0;
  };
  static const Target target = [] {
    Target t;
    const char* e = std::getenv("DHOSMC_FAULT_AT");
    std::string s = e ? e : "";
    const auto colon = s.rfind(':');
    if (colon == std::string::npos) return t;  // a kill boundary (sweep_fault_point)
    const std::string name = s.substr(colon + 1);
    s.resize(colon);
    static const std::pair<const char*, int> known[] = {
        {"ENOSPC", ENOSPC}, {"EIO", EIO}, {"EDQUOT", EDQUOT}, {"EFBIG", EFBIG}, {"EAGAIN", EAGAIN}};
    for (const auto& [text, value] : known)
      if (name == text) t.err = value;
    if (const auto h = s.rfind('#'); h != std::string::npos) {
      t.n = std::strtol(s.c_str() + h + 1, nullptr, 10);
      s.resize(h);
    }
    t.boundary = s;
    return t;
  }();
  if (target.err == 0 || target.boundary != boundary) return 0;
  static std::atomic<long> hits{0};
  return ++hits == target.n ? target.err : 0;
}

}  // namespace dhosmc

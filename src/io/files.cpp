#include "dhosmc/io/files.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

namespace dhosmc {

namespace fs = std::filesystem;

IoError io_error(const std::string& what, const fs::path& path, int err) {
  return IoError("cannot " + what + " " + path.string() + ": " + std::strerror(err));
}

void write_all(int fd, const char* data, std::size_t size, const fs::path& path) {
  for (std::size_t off = 0; off < size;) {
    if (const int e = fault_errno("write")) throw io_error("write", path, e);
    const ssize_t k = ::write(fd, data + off, size - off);
    if (k < 0 && errno == EINTR) continue;
    if (k < 0) throw io_error("write", path, errno);
    if (k == 0) throw io_error("write", path, EIO);
    off += static_cast<std::size_t>(k);
  }
}

void sync_fd(int fd, const fs::path& path) {
  if (const int e = fault_errno("fsync")) throw io_error("sync", path, e);
  if (::fsync(fd) != 0) throw io_error("sync", path, errno);
}

void sync_dir(const fs::path& dir) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw io_error("open", dir, errno);
  const int r = ::fsync(fd), err = errno;
  ::close(fd);
  if (r != 0 && err != EINVAL) throw io_error("sync", dir, err);
}

void write_file_synced(const fs::path& path, const std::string& text) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw io_error("create", path, errno);
  try {
    write_all(fd, text.data(), text.size(), path);
    sync_fd(fd, path);
  } catch (...) {
    ::close(fd);
    throw;
  }
  if (::close(fd) != 0) throw io_error("write", path, errno);
}

std::uint64_t free_bytes(const fs::path& path) {
  std::error_code ec;
  fs::path p = fs::absolute(path, ec);
  if (ec) return std::numeric_limits<std::uint64_t>::max();
  while (!fs::exists(p, ec) && p.has_relative_path()) p = p.parent_path();
  struct statvfs v {};
  if (::statvfs(p.c_str(), &v) != 0) return std::numeric_limits<std::uint64_t>::max();
  return static_cast<std::uint64_t>(v.f_bavail) * v.f_frsize;
}

namespace {

bool is_io_errno(int e) {  // the system's trouble, not the user's argument
  return e == ENOSPC || e == EDQUOT || e == EIO || e == EFBIG || e == EROFS;
}

// Every regular file of `dir` synced, then `dir` itself (gnuplot's files too).
void sync_tree(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const int fd = ::open(e.path().c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw io_error("open", e.path(), errno);
    try {
      sync_fd(fd, e.path());
    } catch (...) {
      ::close(fd);
      throw;
    }
    ::close(fd);
  }
  sync_dir(dir);
}

void checked_rename(const fs::path& from, const fs::path& to) {
  if (const int e = fault_errno("rename")) throw io_error("rename " + from.string() + " to", to, e);
  if (::rename(from.c_str(), to.c_str()) != 0)
    throw io_error("rename " + from.string() + " to", to, errno);
}

// The pid in "<prefix><pid>", or 0.
pid_t pid_of(const std::string& name, const std::string& prefix) {
  if (name.rfind(prefix, 0) != 0 || name.size() == prefix.size()) return 0;
  const std::string digits = name.substr(prefix.size());
  if (digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 9) return 0;
  return static_cast<pid_t>(std::strtol(digits.c_str(), nullptr, 10));
}

// A temporary directory's owner is gone: its pid is not running here and nobody holds its lock
// (a reused pid or another pid namespace keeps it).
bool running(pid_t pid) {
  if (::kill(pid, 0) != 0 && errno == ESRCH) return false;
  // A zombie (killed, not yet reaped) is gone too.
  const std::string stat = "/proc/" + std::to_string(pid) + "/stat";
  if (std::FILE* f = std::fopen(stat.c_str(), "r")) {
    char state = 0;
    const int n = std::fscanf(f, "%*d (%*[^)]) %c", &state);
    std::fclose(f);
    if (n == 1 && (state == 'Z' || state == 'X')) return false;
  }
  return true;
}

bool abandoned(const fs::path& dir, pid_t pid) {
  if (pid == ::getpid() || running(pid)) return false;
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC | O_NOFOLLOW);
  if (fd < 0) return false;
  const bool free = ::flock(fd, LOCK_EX | LOCK_NB) == 0;
  ::close(fd);
  return free;
}

}  // namespace

OutputDirectory::OutputDirectory(const fs::path& target, std::string what)
    : what_(std::move(what)) {
  std::error_code ec;
  if (target.empty()) throw InputError(what_ + ": must not be empty");
  // A symlink to a directory: the directory it names is replaced, the link kept.
  fs::path t = fs::absolute(target, ec).lexically_normal();
  if (ec) throw InputError(what_ + ": " + ec.message());
  if (fs::is_symlink(t, ec)) {
    t = fs::canonical(t, ec);
    if (ec) throw InputError(what_ + ": a symbolic link that leads nowhere: " + ec.message());
  }
  if (!t.has_filename()) t = t.parent_path();  // a trailing '/'
  if (fs::exists(t, ec) && !fs::is_directory(t, ec))
    throw InputError(what_ + ": exists and is not a directory");
  // A directory the user cannot write into is not replaced behind their back.
  if (fs::exists(t, ec) && ::access(t.c_str(), W_OK | X_OK) != 0)
    throw InputError(what_ + ": cannot write into the directory: " + std::strerror(errno));
  target_ = t;
  parent_ = t.parent_path();
  const std::string name = t.filename().string();
  auto fail = [&](const fs::path& p, int err) {
    const std::string msg =
        what_ + ": cannot create the directory " + p.string() + ": " + std::strerror(err);
    if (is_io_errno(err)) throw IoError(msg);
    throw InputError(msg);
  };
  // Missing parents are made now (the temporary directory sits beside the target) and removed
  // again if nothing is committed.
  std::vector<fs::path> missing;
  for (fs::path p = parent_; !p.empty() && !fs::exists(p, ec); p = p.parent_path()) {
    missing.push_back(p);
    if (p == p.parent_path()) break;
  }
  for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
    if (::mkdir(it->c_str(), 0777) != 0 && errno != EEXIST) {
      const int err = errno;
      for (auto c = created_.rbegin(); c != created_.rend(); ++c) ::rmdir(c->c_str());
      fail(*it, err);
    }
    created_.push_back(*it);
  }
  if (!fs::is_directory(parent_, ec)) fail(parent_, ENOTDIR);
  // A mount point's parent is another file system: build inside the target instead.
  struct stat st_target {
  }, st_parent{};
  inside_ = ::stat(t.c_str(), &st_target) == 0 && ::stat(parent_.c_str(), &st_parent) == 0 &&
            st_target.st_dev != st_parent.st_dev;
  const std::string prefix = inside_ ? ".dhosmc.tmp-" : "." + name + ".tmp-";
  const fs::path where = inside_ ? target_ : parent_;
  clean_stale(where, prefix);
  tmp_ = where / (prefix + std::to_string(::getpid()));
  fs::remove_all(tmp_, ec);  // ours from an earlier OutputDirectory of this process
  if (::mkdir(tmp_.c_str(), 0777) != 0) {
    const int err = errno;
    for (auto c = created_.rbegin(); c != created_.rend(); ++c) ::rmdir(c->c_str());
    created_.clear();
    fail(tmp_, err);
  }
  // The lock tells a later run that this directory is in use, whatever its pid then means.
  lock_fd_ = ::open(tmp_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (lock_fd_ >= 0) ::flock(lock_fd_, LOCK_EX | LOCK_NB);
}

void OutputDirectory::clean_stale(const fs::path& where, const std::string& prefix) {
  std::error_code ec;
  const std::string name = target_.filename().string();
  const std::string old_prefix = "." + name + ".old-";
  for (fs::directory_iterator it(where, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string entry = it->path().filename().string();
    if (pid_t pid = pid_of(entry, prefix); pid > 0 && abandoned(it->path(), pid)) {
      fs::remove_all(it->path(), ec);
    } else if (pid = inside_ ? 0 : pid_of(entry, old_prefix);
               pid > 0 && abandoned(it->path(), pid)) {
      // Killed between the two renames of a replacement: the old results come back.
      if (!fs::exists(target_, ec))
        fs::rename(it->path(), target_, ec);
      else
        fs::remove_all(it->path(), ec);
    }
  }
}

OutputDirectory::~OutputDirectory() {
  std::error_code ec;
  if (!committed_) {
    fs::remove_all(tmp_, ec);
    for (auto c = created_.rbegin(); c != created_.rend(); ++c) ::rmdir(c->c_str());
  }
  if (lock_fd_ >= 0) ::close(lock_fd_);
}

void OutputDirectory::commit() {
  std::error_code ec;
  sync_tree(tmp_);
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(tmp_)) files.push_back(e.path().filename());
  if (!fs::exists(target_, ec)) {
    // rename(2) of a directory is atomic: the target appears complete or not at all.
    checked_rename(tmp_, target_);
    committed_ = true;
    sync_dir(parent_);
    return;
  }
  // Replace whole only a directory of regular files that is not where anyone stands.
  bool whole = !inside_;
  std::vector<fs::path> foreign;  // the old directory's files the new one lacks
  for (const auto& e : fs::directory_iterator(target_, ec)) {
    if (!whole) break;
    if (!e.is_regular_file() || e.is_symlink()) whole = false;
    const fs::path f = e.path().filename();
    if (!fs::exists(tmp_ / f)) foreign.push_back(f);
  }
  const fs::path cwd = fs::current_path(ec);
  const auto [end, _] = std::mismatch(target_.begin(), target_.end(), cwd.begin(), cwd.end());
  if (!ec && end == target_.end()) whole = false;  // the target is the cwd or an ancestor
  for (const fs::path& f : foreign) {
    if (!whole) break;
    if (::link((target_ / f).c_str(), (tmp_ / f).c_str()) != 0) whole = false;
  }
  if (!whole) {
    for (const fs::path& f : foreign) fs::remove(tmp_ / f, ec);
    commit_by_files(files);
    return;
  }
  struct stat st {};
  if (::stat(target_.c_str(), &st) == 0) ::chmod(tmp_.c_str(), st.st_mode & 07777);
  sync_dir(tmp_);
  if (const int e = fault_errno("rename")) throw io_error("replace", target_, e);
  if (::renameat2(AT_FDCWD, tmp_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) == 0) {
    committed_ = true;  // tmp_ now holds the old results
    sync_dir(parent_);
    fs::remove_all(tmp_, ec);
    return;
  }
  if (errno != EINVAL && errno != ENOSYS && errno != ENOTSUP)
    throw io_error("replace", target_, errno);
  const fs::path old =
      parent_ / ('.' + target_.filename().string() + ".old-" + std::to_string(::getpid()));
  checked_rename(target_, old);
  try {
    checked_rename(tmp_, target_);
  } catch (...) {
    fs::rename(old, target_, ec);  // put the old results back
    throw;
  }
  committed_ = true;
  sync_dir(parent_);
  fs::remove_all(old, ec);
}

void OutputDirectory::commit_by_files(const std::vector<fs::path>& files) {
  std::error_code ec;
  for (const fs::path& f : files) {
    if (fs::is_directory(target_ / f, ec))
      throw IoError(what_ + ": cannot replace the directory " + (target_ / f).string() +
                    " by a file of the same name");
  }
  for (const fs::path& f : files) {
    checked_rename(tmp_ / f, target_ / f);
    changed_ = true;
  }
  committed_ = true;
  sync_dir(target_);
  fs::remove_all(tmp_, ec);
}

void write_file_atomically(const std::string& path, const std::string& text,
                           const AtomicWrite& how) {
  const std::string tmp =
      path + (how.tmp_suffix.empty() ? ".tmp-" + std::to_string(::getpid()) : how.tmp_suffix);
  const std::string name = std::filesystem::path(path).filename().string();
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    const int err = errno;
    if (!how.folder_is_argument) throw io_error("create", tmp, err);
    const std::string msg = "cannot write output file \"" + path + "\": " + std::strerror(err);
    if (err == ENOSPC || err == EDQUOT || err == EIO || err == EFBIG) throw IoError(msg);
    throw InputError(msg);  // a folder that does not exist or is not writable: the argument
  }
  try {
    write_all(fd, text.data(), text.size(), path);  // messages name the file the user asked for
    sync_fd(fd, path);
    const int closed = ::close(fd);
    fd = -1;
    if (closed != 0) throw io_error("write", path, errno);
  } catch (...) {
    if (fd >= 0) ::close(fd);
    std::remove(tmp.c_str());
    throw;
  }
  if (how.boundary) how.boundary((name + ".tmp").c_str());
  if (const int e = fault_errno("rename"); e != 0 || std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = e ? e : errno;
    std::remove(tmp.c_str());
    throw io_error("rename " + tmp + " to", path, err);
  }
  const auto dir = std::filesystem::path(path).parent_path();
  sync_dir(dir.empty() ? std::filesystem::path(".") : dir);
  if (how.boundary) how.boundary(name.c_str());
}

int lock_output_directory(const fs::path& dir, const std::string& busy) {
  const std::string out = "--out " + dir.string();
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw InputError(out + ": exists and is not a directory");
  if (!fs::exists(dir, ec)) {
    fs::create_directories(dir, ec);
    if (ec) throw InputError(out + ": cannot create the directory: " + ec.message());
  }
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw InputError(out + ": cannot open the directory: " + std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd);
    if (err == EWOULDBLOCK) throw InputError(out + busy);
    throw InputError(out + ": cannot lock the directory: " + std::strerror(err));
  }
  return fd;
}

}  // namespace dhosmc

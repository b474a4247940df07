// Output files that are never partial: every write checked, synced, and moved into place only
// once complete (docs/limits.md, "Outputs").
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "dhosmc/detail/fault_injection.hpp"
#include "dhosmc/error.hpp"

namespace dhosmc {

/// IoError "cannot <what> <path>: <strerror(err)>".
IoError io_error(const std::string& what, const std::filesystem::path& path, int err);

/// Writes all of `data` to `fd` (retrying short writes and EINTR); throws IoError naming `path`.
/// A fault boundary "write" (see fault_errno).
void write_all(int fd, const char* data, std::size_t size, const std::filesystem::path& path);

/// fsync(fd); throws IoError naming `path`.
void sync_fd(int fd, const std::filesystem::path& path);

/// fsync of a directory (its entries durable); errors other than EINVAL (a file system that
/// cannot sync directories) throw IoError.
void sync_dir(const std::filesystem::path& dir);

/// Writes `text` to `path` (created or truncated), synced; throws IoError.
void write_file_synced(const std::filesystem::path& path, const std::string& text);

/// Free bytes for an unprivileged user on the file system of `path` or of its nearest existing
/// ancestor (statvfs f_bavail × f_frsize); UINT64_MAX when unknown.
std::uint64_t free_bytes(const std::filesystem::path& path);

/// Makes the output directory `dir` (and its parents) if missing and takes an exclusive,
/// non-blocking flock on it; returns the descriptor holding the lock. The lock is on the
/// directory, not on a file in it that is replaced by renames. InputError "--out <dir>: ..." if
/// `dir` is not a directory, cannot be made or opened, or cannot be locked; `busy` is appended
/// when another process holds the lock.
int lock_output_directory(const std::filesystem::path& dir, const std::string& busy);

/// How write_file_atomically names its temporary file and classifies failures.
struct AtomicWrite {
  /// The temporary file is `<path><tmp_suffix>`; empty: `.tmp-<pid>` (writers that may run at
  /// once never share one). A writer that holds a lock on the folder uses a fixed ".tmp".
  std::string tmp_suffix;
  /// Whether a folder that does not exist or cannot be written is the user's argument
  /// (InputError) — true for an --out the user named, false for a folder the program made
  /// (IoError: permission lost mid-run).
  bool folder_is_argument = true;
  /// Called with the file's name after the temporary file is complete and synced, and again
  /// after the rename ("<name>.tmp", "<name>"): crash-consistency tests stop there.
  void (*boundary)(const char*) = nullptr;
};

/// Writes `text` to `path` atomically: the temporary file written, synced, renamed over `path`
/// and the folder synced (a reader sees the old file or the whole new one); on any failure the
/// temporary file is removed. No space, quota or an I/O error is an IoError.
void write_file_atomically(const std::string& path, const std::string& text,
                           const AtomicWrite& how = {});

/// A directory of outputs built aside and moved into place whole. The files are written into
/// path(), a temporary directory beside the target (`.<name>.tmp-<pid>` in its parent; inside the
/// target, `.dhosmc.tmp-<pid>`, when the target is a mount point). commit() syncs every file and
/// moves them into place; without a commit (an error, a refusal) the destructor removes the
/// temporary directory and any parent directory it created, and an existing target is left as it
/// was. Replacing an existing target: the new directory and the old are exchanged in one
/// renameat2(RENAME_EXCHANGE) (files of the old directory that the new one lacks are hard-linked
/// into it first, so they are kept), then the old is deleted; where exchange is not supported,
/// the old is renamed to `.<name>.old-<pid>`, the new renamed in, the old deleted (a crash between
/// those renames leaves the old results there, restored by the next run). A target holding
/// subdirectories or other non-regular files, the working directory or one of its ancestors, or a
/// mount point is updated file by file instead (each file replaced by a rename). Temporary
/// directories of killed runs (their process gone, their lock free) are removed, or restored for
/// `.old-`, by the next run into the same target.
class OutputDirectory {
 public:
  /// `what` names the target in messages, e.g. "--out results". Throws InputError if the
  /// target exists and is not a directory or the temporary directory cannot be created (IoError
  /// when the system reports no space, quota or an I/O error).
  OutputDirectory(const std::filesystem::path& target, std::string what);
  ~OutputDirectory();
  OutputDirectory(const OutputDirectory&) = delete;
  OutputDirectory& operator=(const OutputDirectory&) = delete;

  /// Where to write the outputs until commit().
  const std::filesystem::path& path() const { return tmp_; }
  /// Syncs and moves the outputs into the target; throws IoError (the target then unchanged, or
  /// in the file-by-file case, each file either old or new).
  void commit();
  /// After a failed commit(): true if some files of the target were already replaced (the
  /// file-by-file case only).
  bool target_changed() const { return changed_; }

 private:
  void clean_stale(const std::filesystem::path& where, const std::string& prefix);
  void commit_by_files(const std::vector<std::filesystem::path>& files);
  std::filesystem::path target_, parent_, tmp_;
  std::string what_;
  std::vector<std::filesystem::path> created_;  // parent directories made, deepest last
  int lock_fd_ = -1;
  bool inside_ = false, committed_ = false, changed_ = false;
};

}  // namespace dhosmc

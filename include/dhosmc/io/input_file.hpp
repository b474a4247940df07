// Input files read whole, bounded: regular files only, at most a stated size (docs/limits.md).
#pragma once

#include <cstddef>
#include <string>

namespace dhosmc {

/// The largest input file (scenario TOML, design JSON): 16 MiB.
inline constexpr std::size_t kMaxInputFileBytes = std::size_t{16} << 20;

/// The bytes of an input file, read through one descriptor: InputError naming `what` (e.g.
/// `design file "g.json"`) if it cannot be opened, is not a regular file (a FIFO, a device such
/// as /dev/zero, a directory: checked with fstat after opening, so it cannot change in between),
/// or holds more than `limit` bytes (also when it grows while being read).
std::string read_input_file(const std::string& path, const std::string& what,
                            std::size_t limit = kMaxInputFileBytes);

}  // namespace dhosmc

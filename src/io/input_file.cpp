#include "dhosmc/io/input_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "dhosmc/error.hpp"

namespace dhosmc {

std::string read_input_file(const std::string& path, const std::string& what, std::size_t limit) {
  // O_NONBLOCK: opening a FIFO must not wait for a writer; fstat then refuses it.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
  if (fd < 0) throw InputError(what + " cannot be opened (" + std::strerror(errno) + ")");
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0)
    throw InputError(what + " cannot be read (" + std::strerror(errno) + ")");
  const std::string limit_text =
      std::to_string(limit >> 20) + " MiB (" + std::to_string(limit) + " bytes)";
  if (!S_ISREG(st.st_mode))
    throw InputError(what + " is not a regular file (but a device, FIFO, socket or directory); " +
                     "inputs must be regular files of at most " + limit_text);
  if (static_cast<std::uintmax_t>(st.st_size) > limit)
    throw InputError(what + " has " + std::to_string(st.st_size) +
                     " bytes, more than the limit of " + limit_text);
  // Read at most limit + 1 bytes: a file that grows past the limit meanwhile is caught too.
  std::string text(static_cast<std::size_t>(st.st_size) + 1, '\0');
  std::size_t used = 0;
  for (;;) {
    if (used == text.size()) {
      if (text.size() > limit) break;
      text.resize(std::min(limit + 1, 2 * text.size()));
    }
    const ssize_t k = ::read(fd, text.data() + used, text.size() - used);
    if (k < 0 && errno == EINTR) continue;
    if (k < 0) throw InputError(what + " cannot be read (" + std::strerror(errno) + ")");
    if (k == 0) break;
    used += static_cast<std::size_t>(k);
  }
  if (used > limit)
    throw InputError(what + " grew beyond the limit of " + limit_text + " while being read");
  text.resize(used);
  return text;
}

}  // namespace dhosmc

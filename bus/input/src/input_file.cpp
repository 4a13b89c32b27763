#include "hil/input/input_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace hil::input {
namespace {

std::string errno_text(int e) {
  return std::strerror(e);
}

// Opens and checks; returns the descriptor and fills `st`.
int open_checked(const std::string& path, std::string_view what, struct stat& st) {
  if (path.empty()) throw InputFileError(std::string(what) + ": empty file name");
  int fd = -1;
  do fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  while (fd < 0 && errno == EINTR);
  if (fd < 0) {
    const int e = errno;
    throw InputFileError(path + ": cannot open the " + std::string(what) + ": " + errno_text(e));
  }
  if (::fstat(fd, &st) != 0) {
    const int e = errno;
    ::close(fd);
    throw InputFileError(path + ": cannot stat the " + std::string(what) + ": " + errno_text(e));
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    throw InputFileError(path + ": not a regular file (" + file_kind(st.st_mode) + "): the " +
                         std::string(what) + " must be a regular file");
  }
  // Back to blocking reads: a regular file never blocks, and some file systems refuse O_NONBLOCK reads.
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags >= 0) (void)::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
  return fd;
}

std::string limit_text(std::size_t bytes) {
  if (bytes >= (1u << 20) && bytes % (1u << 20) == 0) return std::to_string(bytes >> 20) + " MiB";
  if (bytes >= 1024 && bytes % 1024 == 0) return std::to_string(bytes >> 10) + " KiB";
  return std::to_string(bytes) + " bytes";
}

[[noreturn]] void too_big(const std::string& path, std::string_view what, std::size_t max_bytes,
                          const std::string& size) {
  throw InputFileError(path + ": " + size + ", more than the " + limit_text(max_bytes) + " a " +
                       std::string(what) + " may have (docs/bad-input.md)");
}

}  // namespace

const char* file_kind(unsigned mode) {
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISLNK(mode)) return "a symbolic link";
  if (S_ISREG(mode)) return "a regular file";
  return "not a file";
}

int open_input_file(const std::string& path, std::string_view what) {
  struct stat st {};
  return open_checked(path, what, st);
}

std::string read_input_file(const std::string& path, std::size_t max_bytes, std::string_view what) {
  struct stat st {};
  const int fd = open_checked(path, what, st);
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  if (st.st_size < 0 || static_cast<unsigned long long>(st.st_size) > max_bytes)
    too_big(path, what, max_bytes, std::to_string(static_cast<long long>(st.st_size)) + " bytes");
  std::string out;
  out.resize(static_cast<std::size_t>(st.st_size));
  std::size_t got = 0;
  // Read to the end (a file may be longer than fstat said, e.g. in /proc), never beyond the limit.
  for (;;) {
    if (got == out.size()) {
      if (out.size() > max_bytes) too_big(path, what, max_bytes, "more than " + limit_text(max_bytes));
      out.resize(std::min<std::size_t>(max_bytes + 1, std::max<std::size_t>(out.size() * 2, 4096)));
    }
    const ssize_t n = ::read(fd, out.data() + got, out.size() - got);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int e = errno;
      throw InputFileError(path + ": cannot read the " + std::string(what) + ": " + errno_text(e));
    }
    if (n == 0) break;
    got += static_cast<std::size_t>(n);
  }
  if (got > max_bytes) too_big(path, what, max_bytes, "more than " + limit_text(max_bytes));
  out.resize(got);
  return out;
}

}  // namespace hil::input

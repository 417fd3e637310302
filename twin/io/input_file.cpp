#include "twin/io/input_file.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "twin/io/data_files.h"

namespace scantwin::io {

namespace {

std::string bytes(std::size_t n) {
  if (n >= (std::size_t{1} << 30) && n % (std::size_t{1} << 30) == 0) return std::to_string(n >> 30) + " GiB";
  if (n >= (std::size_t{1} << 20) && n % (std::size_t{1} << 20) == 0) return std::to_string(n >> 20) + " MiB";
  return std::to_string(n) + " bytes";
}

const char* kind_of(mode_t m) {
  if (S_ISCHR(m)) return "character device";
  if (S_ISBLK(m)) return "block device";
  if (S_ISSOCK(m)) return "socket";
  return "special file";
}

struct Fd {
  int fd;
  ~Fd() { ::close(fd); }
};

}  // namespace

MemoryStream::MemoryStream(const std::string& text)
    : std::istream(nullptr), buffer_(text.data(), text.data() + text.size()) {
  rdbuf(&buffer_);
}

std::string read_input_file(const std::string& path, std::size_t max_bytes) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw DataError(path, 0, std::string("cannot open file for reading: ") + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) throw DataError(path, 0, "is a directory, not a file");
  const bool fifo = S_ISFIFO(st.st_mode);
  if (!S_ISREG(st.st_mode) && !fifo)
    throw DataError(path, 0, std::string("is a ") + kind_of(st.st_mode) + ", not a regular file");
  const std::string too_large = "is larger than " + bytes(max_bytes) + ", the most this input may have";
  if (!fifo && static_cast<unsigned long long>(st.st_size) > max_bytes) throw DataError(path, 0, too_large);
  // A FIFO is opened without blocking (open() itself would wait for a writer), then given
  // kFifoWriterWaitMs for its writer to send data or close.
  Fd f{::open(path.c_str(), O_RDONLY | O_CLOEXEC | (fifo ? O_NONBLOCK : 0))};
  if (f.fd < 0) throw DataError(path, 0, std::string("cannot open file for reading: ") + std::strerror(errno));
  if (fifo) {
    pollfd p{f.fd, POLLIN, 0};
    int r;
    do r = ::poll(&p, 1, kFifoWriterWaitMs); while (r < 0 && errno == EINTR);
    if (r == 0)
      throw DataError(path, 0, "is a FIFO with no writer (nothing arrived within " +
                                   std::to_string(kFifoWriterWaitMs / 1000) + " s); write the data to a regular file");
    const int flags = ::fcntl(f.fd, F_GETFL);
    if (flags >= 0) ::fcntl(f.fd, F_SETFL, flags & ~O_NONBLOCK);
  }
  std::string out;
  if (!fifo) out.reserve(static_cast<std::size_t>(st.st_size));
  char buf[1 << 16];
  while (true) {
    const ssize_t n = ::read(f.fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw DataError(path, 0, std::string("read failed: ") + std::strerror(errno));
    }
    if (n == 0) break;
    if (out.size() + static_cast<std::size_t>(n) > max_bytes) throw DataError(path, 0, too_large);
    out.append(buf, static_cast<std::size_t>(n));
  }
  return out;
}

}  // namespace scantwin::io

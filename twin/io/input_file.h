// Every input file is read here, once, whole: what it is is checked before a byte is read, so a
// device (/dev/zero), a FIFO with no writer or a huge (e.g. sparse) file is one clear error instead
// of memory growth or a hang, and a pipe such as `<(cat good.cbf)` is read only once.
#pragma once

#include <cstddef>
#include <istream>
#include <streambuf>
#include <string>

namespace scantwin::io {

// Size bounds of the inputs, in bytes. errors.csv of a long scan is the largest file we read (a
// 4-region, 12 s scan at 2 kHz is 4 MB; the scenario loader bounds an exported record to ~600 MB).
inline constexpr std::size_t kMaxCsvBytes = std::size_t{1} << 30;       // 1 GiB: plant, controller, errors, disturbance
inline constexpr std::size_t kMaxCbfBytes = std::size_t{1} << 30;       // 1 GiB: a CBF problem
inline constexpr std::size_t kMaxSettingsBytes = std::size_t{16} << 20;  // 16 MiB: filter.json, design.yaml, scenario YAML
// How long a FIFO (or pipe) input may stay without a writer before it is refused, in ms: the writer
// of `<(cat file)` is already running, a FIFO nobody writes would block the read forever.
inline constexpr int kFifoWriterWaitMs = 2000;

// The whole content of the input file `path`. Throws io::DataError(path, 0, problem) when it does not
// exist or cannot be opened, is a directory, is not a regular file (a device, a socket), is a FIFO with
// no writer within kFifoWriterWaitMs, or holds more than `max_bytes` (checked on the declared size before
// reading, and while reading a pipe).
std::string read_input_file(const std::string& path, std::size_t max_bytes);

// An std::istream over a string without copying it (the string must outlive the stream).
class MemoryStream : public std::istream {
 public:
  explicit MemoryStream(const std::string& text);

 private:
  struct Buffer : std::streambuf {
    Buffer(const char* b, const char* e) { setg(const_cast<char*>(b), const_cast<char*>(b), const_cast<char*>(e)); }
  } buffer_;
};

}  // namespace scantwin::io

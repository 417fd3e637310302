#include "twin/io/output_paths.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <filesystem>

namespace scantwin::io {

namespace fs = std::filesystem;

bool same_file(const std::string& a, const std::string& b) {
  std::error_code ec_a, ec_b;
  const fs::path ca = fs::weakly_canonical(a, ec_a), cb = fs::weakly_canonical(b, ec_b);
  if (!ec_a && !ec_b && ca == cb) return true;
  std::error_code ec;
  return fs::exists(a, ec) && fs::exists(b, ec) && fs::equivalent(a, b, ec);
}

std::string output_problem(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return "is a directory";
  // An atomic write renames a temporary file over the path: a device or FIFO would be replaced.
  if (fs::exists(fs::symlink_status(path, ec)) && !fs::is_regular_file(path, ec))
    return "exists and is not a regular file";
  const fs::path dir = fs::path(path).parent_path().empty() ? fs::path(".") : fs::path(path).parent_path();
  if (!fs::is_directory(dir, ec)) return "directory '" + dir.string() + "' does not exist";
  if (::access(dir.c_str(), W_OK) != 0) return "directory '" + dir.string() + "' is not writable";
  // access() says yes for root on a read-only or virtual file system (/proc): the temporary file of
  // the atomic write is created there, so try to create one now, before any long computation.
  const fs::path probe = dir / ("." + fs::path(path).filename().string() + ".probe-" + std::to_string(::getpid()));
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) return "cannot create a file in directory '" + dir.string() + "': " + std::strerror(errno);
  ::close(fd);
  ::unlink(probe.c_str());
  return "";
}

std::string check_output_paths(const NamedPaths& inputs, const NamedPaths& outputs) {
  auto line = [](const std::string& path, const std::string& flag, const std::string& problem) {
    return path + ":0: " + flag + ": " + problem;
  };
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const auto& [flag, path] = outputs[i];
    if (path.empty()) continue;
    if (const std::string p = output_problem(path); !p.empty()) return line(path, flag, "cannot write here: " + p);
    for (const auto& [in_flag, in_path] : inputs)
      if (!in_path.empty() && same_file(path, in_path))
        return line(path, flag, "is the " + in_flag + " input file (writing would overwrite it)");
    for (std::size_t j = 0; j < i; ++j)
      if (!outputs[j].second.empty() && same_file(path, outputs[j].second))
        return line(path, flag, "is also the " + outputs[j].first + " output");
  }
  return "";
}

}  // namespace scantwin::io

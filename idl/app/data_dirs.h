// Where a ScanTwin executable finds its data at run time: the DDS profile
// (scantwin_dds_profiles.xml) and the scenarios. Nothing is fixed at build time alone, so a
// relocated install (cmake --install --prefix P, the .deb, dpkg -x into any folder) works:
//   1. the environment: SCANTWIN_DDS_PROFILES (the profile file), SCANTWIN_DATA_DIR (a folder
//      holding scantwin_dds_profiles.xml and scenarios/);
//   2. next to the executable: <dir of /proc/self/exe>/../share/scantwin (the installed layout,
//      CMAKE_INSTALL_BINDIR next to CMAKE_INSTALL_DATADIR/scantwin);
//   3. the source tree this build came from, only when the executable runs from that build tree (an
//      installed or extracted copy never falls back to files of the machine it was built on).
// A variable that is set but names nothing is an error (never silently another file).
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace scantwin::app {

// The folder of the running executable ("" when /proc/self/exe is unreadable).
inline std::filesystem::path executable_dir() {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path() : self.parent_path();
}

// Whether the running executable lies inside `binary_dir` (the build tree it was built in).
inline bool running_from_build_tree(const std::string& binary_dir) {
  if (binary_dir.empty()) return false;
  std::error_code ec;
  const auto exe = std::filesystem::weakly_canonical(executable_dir(), ec).string();
  const auto tree = std::filesystem::weakly_canonical(binary_dir, ec).string();
  return !exe.empty() && !tree.empty() && (exe == tree || exe.rfind(tree + "/", 0) == 0);
}

// The data folders in lookup order (2 and 3 above; 1 is SCANTWIN_DATA_DIR, first when set).
// `source_dir`: the build's source tree (its files are under idl/ and scenarios/ there).
inline std::vector<std::filesystem::path> data_dirs() {
  std::vector<std::filesystem::path> dirs;
  if (const char* d = std::getenv("SCANTWIN_DATA_DIR"); d != nullptr && d[0] != '\0') dirs.emplace_back(d);
  if (const auto exe = executable_dir(); !exe.empty()) dirs.push_back(exe.parent_path() / "share" / "scantwin");
  return dirs;
}

// The DDS profile: SCANTWIN_DDS_PROFILES, else scantwin_dds_profiles.xml in data_dirs(), else
// `built` (the source tree's idl/scantwin_dds_profiles.xml) when running from the build tree
// `binary_dir`. Throws std::runtime_error with one line saying where it looked when there is none.
inline std::string find_dds_profiles(const std::string& built, const std::string& binary_dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (const char* f = std::getenv("SCANTWIN_DDS_PROFILES"); f != nullptr && f[0] != '\0') {
    if (fs::is_regular_file(f, ec)) return f;
    throw std::runtime_error(std::string("SCANTWIN_DDS_PROFILES=") + f + ": no such file");
  }
  if (const char* d = std::getenv("SCANTWIN_DATA_DIR"); d != nullptr && d[0] != '\0' && !fs::is_directory(d, ec))
    throw std::runtime_error(std::string("SCANTWIN_DATA_DIR=") + d + ": no such folder");
  std::string looked;
  for (const auto& dir : data_dirs()) {
    const fs::path p = dir / "scantwin_dds_profiles.xml";
    if (fs::is_regular_file(p, ec)) return p.string();
    looked += (looked.empty() ? "" : ", ") + p.string();
  }
  if (!built.empty() && running_from_build_tree(binary_dir)) {
    if (fs::is_regular_file(built, ec)) return built;
    looked += (looked.empty() ? "" : ", ") + built;
  }
  throw std::runtime_error("no DDS profile scantwin_dds_profiles.xml (looked in " + looked +
                           "): set SCANTWIN_DDS_PROFILES=FILE or SCANTWIN_DATA_DIR=DIR, or pass --dds-profiles FILE");
}

// A scenario named on the command line: the path itself when it exists; else, for a bare name
// (no '/'), NAME or NAME.yaml in the scenarios/ folder of data_dirs() or, from the build tree
// `binary_dir`, of `source_dir`. Returns the argument unchanged when nothing matches (the loader
// then says the file is missing).
inline std::string resolve_scenario(const std::string& arg, const std::string& source_dir, const std::string& binary_dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (arg.empty() || fs::exists(arg, ec) || arg.find('/') != std::string::npos) return arg;
  std::vector<fs::path> dirs = data_dirs();
  if (!source_dir.empty() && running_from_build_tree(binary_dir)) dirs.emplace_back(source_dir);
  for (const auto& dir : dirs)
    for (const std::string& name : {arg, arg + ".yaml"})
      if (const fs::path p = dir / "scenarios" / name; fs::is_regular_file(p, ec)) return p.string();
  return arg;
}

// The scenarios folder `twin regress` runs without arguments: ./scenarios when it exists, else the
// installed one (data_dirs()), else (from the build tree `binary_dir`) the source tree's.
inline std::string default_scenarios_dir(const std::string& source_dir, const std::string& binary_dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory("scenarios", ec)) return "scenarios";
  for (const auto& dir : data_dirs())
    if (fs::is_directory(dir / "scenarios", ec)) return (dir / "scenarios").string();
  if (!source_dir.empty() && running_from_build_tree(binary_dir) && fs::is_directory(fs::path(source_dir) / "scenarios", ec))
    return (fs::path(source_dir) / "scenarios").string();
  return "scenarios";
}

}  // namespace scantwin::app

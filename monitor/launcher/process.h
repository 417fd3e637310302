// Small POSIX helpers shared by the launcher (`twin run`) and the scenario runner (`twin regress`).
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace scantwin::monitor {

// Starts args[0] (a path) with args, stdout and stderr to `log` (truncated), an empty signal
// mask and default SIGINT/SIGTERM dispositions (the parent blocks them; children must not
// inherit that). Throws std::runtime_error when the process cannot be started.
pid_t spawn_logged(const std::vector<std::string>& args, const std::filesystem::path& log);

// Current UTC time as 20261213T054038Z (run folder names).
std::string utc_stamp();
// The same with milliseconds, "20260101T120000.123Z".
std::string utc_stamp_ms();

}  // namespace scantwin::monitor

// libFuzzer harness: filter.json (twin/io parse_json_text + filter_result_from_json) on arbitrary
// bytes; a bad file must be io::DataError. A file that is accepted must round-trip through the writer.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "twin/io/data_files.h"

namespace io = scantwin::io;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  io::FilterResultFile f;
  try {
    f = io::filter_result_from_json(io::parse_json_text(text, "filter.json"), "filter.json", text);
  } catch (const io::DataError&) {
    return 0;
  }
  // Accepted: what the writer makes of it is accepted again, with the same filter.
  const std::string again = io::to_json(f).dump(2);
  const io::FilterResultFile g = io::filter_result_from_json(io::parse_json_text(again, "again.json"), "again.json", again);
  if (g.filter.omega_rad_s != f.filter.omega_rad_s || g.filter.rho != f.filter.rho || g.filter.eta != f.filter.eta ||
      g.alpha != f.alpha || g.feasible != f.feasible || g.axis != f.axis)
    std::abort();
  return 0;
}

// libFuzzer harness: the four CSV readers of twin/io (plant, controller, errors, disturbance) on
// arbitrary bytes. The first byte picks the reader; a bad file must be io::DataError, nothing else
// (any other exception, a crash or a sanitizer report is a bug).
#include <cstddef>
#include <cstdint>
#include <string>

#include "twin/io/data_files.h"
#include "twin/io/input_file.h"

namespace io = scantwin::io;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  io::MemoryStream in(text);
  io::Metadata meta;
  try {
    switch (data[0] % 4) {
      case 0: io::parse_plant_csv(in, "plant.csv", &meta); break;
      case 1: io::parse_controller_csv(in, "controller.csv", {}, &meta); break;
      case 2: io::parse_errors_csv(in, "errors.csv", &meta); break;
      default: io::parse_disturbance_csv(in, "disturbance.csv", {}, &meta); break;
    }
  } catch (const io::DataError&) {
  }
  return 0;
}

// libFuzzer harness: design.yaml (designer/io parse_design_yaml_text) on arbitrary bytes; a bad file
// must be io::DataError, and accepted settings must pass Options::validate().
#include <cstddef>
#include <cstdint>
#include <string>

#include "designer/io/design_yaml.h"
#include "twin/io/data_files.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const scantwin::designer::Options o = scantwin::designer::parse_design_yaml_text(text, "design.yaml");
    o.validate();  // throws (an uncaught exception: a bug) if the reader let a bad value through
  } catch (const scantwin::io::DataError&) {
  }
  return 0;
}

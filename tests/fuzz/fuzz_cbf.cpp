// libFuzzer harness: the CBF reader (designer/io parse_cbf_text) on arbitrary bytes; a bad file must
// be std::runtime_error("FILE:LINE: ..."), and an accepted problem must pass Problem::validate().
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "designer/io/cbf.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const scantwin::socp::CbfProblem p =
        scantwin::socp::parse_cbf_text(std::string(reinterpret_cast<const char*>(data), size), "p.cbf");
    p.problem.validate();
  } catch (const std::runtime_error&) {
  }
  return 0;
}

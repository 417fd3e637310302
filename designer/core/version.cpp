#include "designer/core/version.h"

// Version string of the designer, written into every result file.
namespace scantwin::designer {
const char* version() { return "0.1.0"; }
}  // namespace scantwin::designer

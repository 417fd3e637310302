// Version string of the designer, written into every result file (designer/version.cpp).
#pragma once

namespace scantwin::designer {
const char* version();
}  // namespace scantwin::designer

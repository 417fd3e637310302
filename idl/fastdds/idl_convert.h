// Messages (idl/messages.h) to the fastddsgen types, for code that writes through Fast DDS itself
// (the hostile test peer). Includes the generated header: only idl/fastdds and its tests use it.
#pragma once

#include "idl/messages.h"
#include "scantwin_msgs.h"

namespace scantwin::net {

// Throw std::invalid_argument when the message does not fit the IDL's bounds.
void to_idl(const ErrorChunkMsg& m, msg::ErrorChunk& d);
void to_idl(const FilterSetMsg& m, msg::FilterSet& d);

}  // namespace scantwin::net

// One descriptor per DDS topic: its name, the message type it carries (the template argument),
// the QoS profile its writers and readers get in idl/scantwin_dds_profiles.xml, and how many
// samples the in-process bus (idl/memory_bus.h) keeps for a late reader.
// A new topic of an existing type is one line here; a new type also needs its struct in
// idl/messages.h, its entry in WithMessageTypes (idl/bus.h), and IdlOf, to_idl and from_idl in
// idl/fastdds/fastdds_bus.cpp.
#pragma once

#include <cstddef>

#include "idl/messages.h"

namespace scantwin::net {

template <class T>
struct Topic {
  using Message = T;
  const char* name;         // DDS topic name, shared by every process
  const char* qos_profile;  // data_writer / data_reader profile_name in the profiles XML
  // MemoryBus: samples a reader created later still gets (the TRANSIENT_LOCAL history the
  // node logic depends on); 0 = VOLATILE.
  std::size_t memory_retained;
};

namespace topics {

// The QoS behind each profile name is in the profiles XML only.
inline constexpr Topic<ErrorChunkMsg> errors{"scantwin/errors", "scantwin_errors", 0};
inline constexpr Topic<FrequencyResponseMsg> frf{"scantwin/frf", "scantwin_latched", 1};
inline constexpr Topic<FilterSetMsg> filters{"scantwin/filters", "scantwin_latched", 1};
// TRANSIENT_LOCAL on DDS, but no node logic reads it late: the in-process bus keeps none.
inline constexpr Topic<RmsReportMsg> rms{"scantwin/rms", "scantwin_rms", 0};
inline constexpr Topic<StatusMsg> status{"scantwin/status", "scantwin_status", 64};
inline constexpr Topic<DesignRequestMsg> design_requests{"scantwin/design_requests", "scantwin_requests", 0};

}  // namespace topics

}  // namespace scantwin::net

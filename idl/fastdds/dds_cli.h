// The Fast DDS options of a DDS process, from its command-line flags (idl/app/cli.h).
#pragma once

#include <string>

#include "idl/app/cli.h"
#include "idl/fastdds/fastdds_bus.h"

namespace scantwin::cli {

inline net::FastDdsBusOptions bus_options(const DdsFlags& flags, std::string participant_name) {
  net::FastDdsBusOptions o;
  o.domain_id = flags.domain;
  if (!flags.profiles.empty()) o.profiles_file = flags.profiles;
  o.participant_name = std::move(participant_name);
  return o;
}

}  // namespace scantwin::cli

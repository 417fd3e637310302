// The Fast DDS options of a DDS process, from its command-line flags (idl/app/cli.h).
#pragma once

#include <string>

#include "idl/app/cli.h"
#include "idl/fastdds/fastdds_bus.h"

namespace scantwin::cli {

// participant_name: also the process's security role unless --role names another
// ("designer-request" is the request role).
inline net::FastDdsBusOptions bus_options(const DdsFlags& flags, std::string participant_name) {
  net::FastDdsBusOptions o;
  o.domain_id = flags.domain;
  o.run_id = flags.run_id;
  if (!flags.insecure && !flags.security_dir.empty()) {
    o.security.dir = flags.security_dir;
    o.security.role = !flags.role.empty() ? flags.role
                      : participant_name == "designer-request" ? std::string("request")
                                                               : participant_name;
  }
  if (!flags.profiles.empty()) o.profiles_file = flags.profiles;
  o.participant_name = std::move(participant_name);
  return o;
}

}  // namespace scantwin::cli

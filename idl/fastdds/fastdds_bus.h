// Fast DDS implementation of idl/bus.h. This header has no Fast DDS include: only
// idl/fastdds/fastdds_bus.cpp (and the fastddsgen output) compile against Fast DDS.
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include "idl/bus.h"
#include "idl/app/node_app.h"

namespace scantwin::net {

// A Fast DDS entity could not be created (bad profile file, domain id, QoS ...).
// what() is one line that names the failing call.
class DdsSetupError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The DDS profile, found at run time (idl/app/data_dirs.h: $SCANTWIN_DDS_PROFILES, $SCANTWIN_DATA_DIR,
// <exe>/../share/scantwin, the source tree's idl/scantwin_dds_profiles.xml); "" when there is none.
std::string default_dds_profiles_file();
// Why default_dds_profiles_file() is empty, in one line ("" when it is not).
std::string default_dds_profiles_lookup_error();

// DDS-Security of a participant (Fast DDS builtin PKI-DH authentication, Access-Permissions,
// AES-GCM-GMAC crypto), from a run's PKI folder made by `twin security init DIR`
// (monitor/launcher/security_pki.h; layout: security_files() in idl/security_policy.h).
struct DdsSecurity {
  std::string dir;   // the PKI folder; empty: no security (the explicit --insecure opt-out)
  std::string role;  // the identity to use: stage_sim, designer, monitor, request
  bool enabled() const { return !dir.empty(); }
};

struct FastDdsBusOptions {
  int domain_id = 0;                                    // DDS domain, 0..232
  DdsSecurity security;                                 // off unless a PKI folder is given
  // The run every sample of this bus belongs to: written into each sample, and a received sample
  // of another run is dropped and counted (Reader::rejected_samples). 0: no run (a process
  // started by hand without --run-id talks only to others without one).
  std::uint64_t run_id = 0;
  std::string profiles_file = default_dds_profiles_file();  // Fast DDS XML profiles
  std::string participant_profile = "scantwin_participant";  // UDPv4 127.0.0.1; or "scantwin_participant_shm"
  std::string participant_name = "scantwin";            // shown in discovery tools
  // Throws std::invalid_argument naming the bad field.
  void validate() const;
};

// Creates the participant (after DomainParticipantFactory::load_profiles() and
// load_XML_profiles_file(options.profiles_file)). Refuses to run with Fast DDS's built-in
// transports. Throws DdsSetupError (setup failure) or std::invalid_argument (bad options).
std::unique_ptr<Bus> make_fastdds_bus(const FastDdsBusOptions& options);

// A process = one Fast DDS bus + one node (any class constructed as Node(Bus&, args...) with
// int run() and void stop()), as an Application for run_application() (idl/app/node_app.h).
template <class Node>
class NodeApplication final : public Application {
 public:
  template <class... Args>
  explicit NodeApplication(const FastDdsBusOptions& bus_options, Args&&... args)
      : bus_(make_fastdds_bus(bus_options)), node_(std::make_unique<Node>(*bus_, std::forward<Args>(args)...)) {}
  int run() override { return node_->run(); }
  void stop() override { node_->stop(); }

 private:
  std::unique_ptr<Bus> bus_;  // declared first: destroyed after the node
  std::unique_ptr<Node> node_;
};

}  // namespace scantwin::net

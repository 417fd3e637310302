// Who may write and read which topic under DDS-Security: the one table both the PKI generator
// (the signed permissions document, monitor/launcher/security_pki.cpp) and the receiving side
// (the twin's check of a filter set's sender, stage_sim/node/node_filter_check.cpp) use.
//
// Pure C++: no Fast DDS, no file. A role is a process kind; its identity certificate's subject
// carries the role as its common name (CN=<role>), so the role of an authenticated writer is read
// from the subject Fast DDS authenticated for it (never from a field of the sample).
#pragma once

#include <algorithm>
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "idl/sample_sender.h"
#include "idl/topics.h"

namespace scantwin::net {

// The roles of a run, one identity (certificate + key) each.
inline constexpr std::array<const char*, 4> kSecurityRoles = {"stage_sim", "designer", "monitor", "request"};

inline bool is_security_role(const std::string& role) {
  return std::any_of(kSecurityRoles.begin(), kSecurityRoles.end(), [&](const char* r) { return role == r; });
}

// What one role may do on one topic.
struct TopicGrant {
  const char* topic;
  std::vector<std::string> writers;  // roles allowed to publish
  std::vector<std::string> readers;  // roles allowed to subscribe
};

// The permissions of a run (issue 18): only stage_sim writes errors and FRF, only a designer
// writes filter sets, only the monitor writes RMS reports, only a request identity writes design
// requests; every role writes its own status. Each role reads only what its node reads:
//   stage_sim: filter sets;  designer: FRF, errors, design requests, filter sets (its own, latched),
//   status (the twin's filter_reverted after probation, issue 19);  monitor: FRF, errors, filter sets,
//   status;  request: status (the designer's answer).
inline const std::vector<TopicGrant>& topic_grants() {
  static const std::vector<TopicGrant> g = {
      {topics::errors.name, {"stage_sim"}, {"designer", "monitor"}},
      {topics::frf.name, {"stage_sim"}, {"designer", "monitor"}},
      {topics::filters.name, {"designer"}, {"stage_sim", "designer", "monitor"}},
      {topics::rms.name, {"monitor"}, {}},
      {topics::status.name, {"stage_sim", "designer", "monitor", "request"}, {"designer", "monitor", "request"}},
      {topics::design_requests.name, {"request"}, {"designer"}},
  };
  return g;
}

// Topics `role` may publish (subscribe: `publish` false), in the table's order.
inline std::vector<std::string> topics_of_role(const std::string& role, bool publish) {
  std::vector<std::string> out;
  for (const auto& g : topic_grants()) {
    const auto& roles = publish ? g.writers : g.readers;
    if (std::find(roles.begin(), roles.end(), role) != roles.end()) out.emplace_back(g.topic);
  }
  return out;
}

// The files of a run's PKI folder (written by `twin security init DIR`, read by every participant):
//   DIR/ca.pem, DIR/ca_key.pem         the run's CA (identity CA and permissions CA), its key
//   DIR/governance.xml, .p7s           the governance document and its S/MIME signature by the CA
//   DIR/permissions.xml, .p7s          the grants of every role (topic_grants()), signed likewise
//   DIR/<role>/cert.pem, key.pem       one identity per role, signed by the CA; CN=<role>
struct SecurityFiles {
  std::string ca, governance, permissions, cert, key;
};
inline SecurityFiles security_files(const std::string& dir, const std::string& role) {
  return {dir + "/ca.pem", dir + "/governance.p7s", dir + "/permissions.p7s", dir + "/" + role + "/cert.pem",
          dir + "/" + role + "/key.pem"};
}

}  // namespace scantwin::net

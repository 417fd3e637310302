// The grants of idl/security_policy.h (what the signed permissions document is made from) and the
// reading of a certificate subject's role.
#include <gtest/gtest.h>

#include <set>

#include "idl/security_policy.h"

using namespace scantwin::net;

TEST(SecurityPolicy, EveryTopicHasOneGrantAndOnlyTheIssuesWritersMayWrite) {
  std::set<std::string> seen;
  for (const auto& g : topic_grants()) EXPECT_TRUE(seen.insert(g.topic).second) << g.topic << " granted twice";
  for (const char* t : {topics::errors.name, topics::frf.name, topics::filters.name, topics::rms.name,
                        topics::status.name, topics::design_requests.name})
    EXPECT_EQ(seen.count(t), 1u) << t << " has no grant: every participant would be denied it";
  EXPECT_EQ(topics_of_role("designer", true), (std::vector<std::string>{"scantwin/filters", "scantwin/status"}));
  EXPECT_EQ(topics_of_role("stage_sim", true), (std::vector<std::string>{"scantwin/errors", "scantwin/frf", "scantwin/status"}));
  EXPECT_EQ(topics_of_role("monitor", true), (std::vector<std::string>{"scantwin/rms", "scantwin/status"}));
  EXPECT_EQ(topics_of_role("request", true), (std::vector<std::string>{"scantwin/status", "scantwin/design_requests"}));
  // Each reads only what its node reads (stage_sim: the filter sets it checks).
  EXPECT_EQ(topics_of_role("stage_sim", false), std::vector<std::string>{"scantwin/filters"});
  EXPECT_EQ(topics_of_role("request", false), std::vector<std::string>{"scantwin/status"});
  // designer: what it designs from, its own latched sets, and the twin's status (a set reverted on
  // probation is never republished).
  EXPECT_EQ(topics_of_role("designer", false),
            (std::vector<std::string>{"scantwin/errors", "scantwin/frf", "scantwin/filters", "scantwin/status",
                                      "scantwin/design_requests"}));
  for (const auto& g : topic_grants())
    for (const auto& r : g.writers) EXPECT_TRUE(is_security_role(r)) << r;
  EXPECT_FALSE(is_security_role("attacker"));
}

TEST(SecurityPolicy, TheRoleIsTheCommonNameInEitherSubjectForm) {
  EXPECT_EQ(subject_common_name("/O=ScanTwin/OU=scantwin run 7/CN=designer"), "designer");
  EXPECT_EQ(subject_common_name("CN=designer,OU=scantwin run 7,O=ScanTwin"), "designer");
  EXPECT_EQ(subject_common_name("O=ScanTwin, CN=monitor"), "monitor");
  EXPECT_EQ(subject_common_name("/O=XCN=designer/CN=stage_sim"), "stage_sim") << "CN= inside another value is not the CN";
  EXPECT_EQ(subject_common_name("/O=ScanTwin"), "");
  EXPECT_EQ(subject_common_name(""), "");
  SampleSender s{true, true, "/O=ScanTwin/CN=request"};
  EXPECT_EQ(s.role(), "request");
  EXPECT_EQ(SampleSender{}.role(), "");
}

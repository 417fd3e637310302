// DDS-Security and run isolation of `twin run` (issue 18), with real processes: the PKI checked by
// openssl itself; secure runs attacked by real hostile participants (dds_test_peer attack: a raw
// Fast DDS participant publishing filter sets throughout the run); two runs at once; a foreign run
// forced onto a run's domain. The twin's acceptances are counted from the run's own report
// (stage_sim's filter_accepted events as the monitor recorded them) and from the twin's log.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "idl/security_policy.h"
#include "monitor/launcher/run_isolation.h"
#include "monitor/launcher/security_pki.h"
#include "tests/idl/fastdds/dds_test_util.h"

namespace fs = std::filesystem;
using namespace scantwin;
using namespace scantwin::monitor;
using namespace std::chrono_literals;
using net::testing::spawn_logged;
using net::testing::wait_exit;
using nlohmann::json;

namespace {

const std::string kScenario = std::string(SCANTWIN_SOURCE_DIR) + "/scenarios/paper_x_axis.yaml";
constexpr std::uint32_t kAttackFirstId = 500;  // dds_test_peer attack's design ids

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(SCANTWIN_BINARY_DIR) / "test_security" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string read_file(const fs::path& p) {
  std::ifstream f(p);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

int run_tool(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t p = spawn_logged(args, log.string());
  return p > 0 ? wait_exit(p, 60s) : -1;
}

// `twin run` of the default scenario with this build's executables; args appended.
pid_t start_twin_run(std::vector<std::string> args, const fs::path& log) {
  std::vector<std::string> argv = {SCANTWIN_TWIN, "run", kScenario};
  argv.insert(argv.end(), args.begin(), args.end());
  return spawn_logged(argv, log.string());
}

// A secure `twin run` with the PKI d/pki, into d/run (its log d/twin.log).
pid_t start_secure_run(const fs::path& d, int domain, const std::string& run_id) {
  return start_twin_run({"--security", (d / "pki").string(), "--domain", std::to_string(domain), "--run-id", run_id,
                         "--run-dir", (d / "run").string()},
                        d / "twin.log");
}

// A domain id no run on this machine holds right now (released again: the run takes it).
int free_domain() { return DomainLock::acquire(-1, 150).domain(); }

struct Attack {
  std::string name;
  std::vector<std::string> args;  // after "attack --domain D --run-id R"
  int expected_exit;              // 0: it ran (and found no reader); 6/7: its own stack refused it
  pid_t pid = -1;
  fs::path log;
};

// filter_accepted events of stage_sim in a monitor report, by design id.
std::vector<std::uint32_t> accepted_ids(const json& report) {
  std::vector<std::uint32_t> ids;
  for (const auto& e : report.at("events"))
    if (e.at("process") == "stage_sim" && e.at("event") == "filter_accepted") ids.push_back(e.at("design_id").get<std::uint32_t>());
  return ids;
}

std::size_t attacker_sets_in(const json& report) {
  std::size_t n = 0;
  for (std::uint32_t id : accepted_ids(report)) n += id >= kAttackFirstId ? 1 : 0;
  for (const auto& f : report.value("filters", json::array())) n += f.value("design_id", 0u) >= kAttackFirstId ? 1 : 0;
  return n;
}

json report_of(const fs::path& run) { return json::parse(read_file(run / "report" / "report.json")); }

}  // namespace

// ---- the PKI, checked by openssl itself -----------------------------------------------------

TEST(SecurityPki, IdentitiesVerifyAgainstTheRunCaOnlyAndTheDocumentsAreSigned) {
  const fs::path d = fresh_dir("pki");
  make_run_pki(d / "run");
  make_run_pki(d / "other");
  for (const char* role : net::kSecurityRoles) {
    EXPECT_EQ(run_tool({"/usr/bin/openssl", "verify", "-CAfile", (d / "run" / "ca.pem").string(),
                        (d / "run" / role / "cert.pem").string()},
                       d / "verify.log"),
              0)
        << role << ": " << read_file(d / "verify.log");
    EXPECT_NE(run_tool({"/usr/bin/openssl", "verify", "-CAfile", (d / "run" / "ca.pem").string(),
                        (d / "other" / role / "cert.pem").string()},
                       d / "verify_other.log"),
              0)
        << "a certificate of another CA verified against this run's CA";
    EXPECT_EQ(net::subject_common_name(read_file(d / "run" / role / "subject.txt")), role);
    EXPECT_EQ(fs::status(d / "run" / role / "key.pem").permissions() & fs::perms::group_read, fs::perms::none);
  }
  for (const char* doc : {"governance", "permissions"}) {
    EXPECT_EQ(run_tool({"/usr/bin/openssl", "smime", "-verify", "-text", "-in", (d / "run" / (std::string(doc) + ".p7s")).string(),
                        "-CAfile", (d / "run" / "ca.pem").string(), "-out", (d / (std::string(doc) + ".out")).string()},
                       d / "smime.log"),
              0)
        << doc << ": " << read_file(d / "smime.log");
    std::string signed_text = read_file(d / (std::string(doc) + ".out"));  // S/MIME text: CRLF line ends
    signed_text.erase(std::remove(signed_text.begin(), signed_text.end(), '\r'), signed_text.end());
    EXPECT_EQ(signed_text, read_file(d / "run" / (std::string(doc) + ".xml"))) << "the signed text is not the document";
    EXPECT_NE(run_tool({"/usr/bin/openssl", "smime", "-verify", "-text", "-in", (d / "run" / (std::string(doc) + ".p7s")).string(),
                        "-CAfile", (d / "other" / "ca.pem").string(), "-out", "/dev/null"},
                       d / "smime_other.log"),
              0)
        << doc << " verified against another CA";
  }
  // The permissions: filters published by the designer grant only; errors and FRF by stage_sim only.
  const std::string perm = read_file(d / "run" / "permissions.xml");
  const std::regex grant("<grant name=\"scantwin_(\\w+)\">[\\s\\S]*?</grant>");
  std::set<std::string> filter_writers, error_writers;
  for (auto it = std::sregex_iterator(perm.begin(), perm.end(), grant); it != std::sregex_iterator(); ++it) {
    const std::string g = (*it)[0];
    const std::string pub = g.substr(0, g.find("<subscribe>"));
    if (pub.find("<topic>scantwin/filters</topic>") != std::string::npos) filter_writers.insert((*it)[1]);
    if (pub.find("<topic>scantwin/errors</topic>") != std::string::npos) error_writers.insert((*it)[1]);
    EXPECT_NE(g.find("<default>DENY</default>"), std::string::npos);
  }
  EXPECT_EQ(filter_writers, std::set<std::string>{"designer"});
  EXPECT_EQ(error_writers, std::set<std::string>{"stage_sim"});
  EXPECT_NE(read_file(d / "run" / "governance.xml").find("<allow_unauthenticated_participants>false"), std::string::npos);
  // Never overwritten.
  EXPECT_THROW(make_run_pki(d / "run"), std::invalid_argument);
  // An expired identity signed by the run's CA: openssl refuses it for its date.
  const std::time_t now = std::time(nullptr);
  make_identity(d / "run", "expired", "designer", now - 10 * 86400, now - 9 * 86400);
  EXPECT_NE(run_tool({"/usr/bin/openssl", "verify", "-CAfile", (d / "run" / "ca.pem").string(),
                      (d / "run" / "expired" / "cert.pem").string()},
                     d / "verify_expired.log"),
            0);
  EXPECT_NE(read_file(d / "verify_expired.log").find("expired"), std::string::npos) << read_file(d / "verify_expired.log");
}

TEST(SecurityPki, TwinSecurityInitRefusesANonEmptyFolderWithStatus2) {
  const fs::path d = fresh_dir("init");
  EXPECT_EQ(run_tool({SCANTWIN_TWIN, "security", "init", (d / "pki").string()}, d / "init.log"), 0) << read_file(d / "init.log");
  EXPECT_EQ(run_tool({SCANTWIN_TWIN, "security", "init", (d / "pki").string()}, d / "again.log"), 2);
  EXPECT_NE(read_file(d / "again.log").find("never overwritten"), std::string::npos) << read_file(d / "again.log");
}

// ---- a secure run under attack ----------------------------------------------------------------

TEST(SecureRun, HostileParticipantsPublishFilterSetsThroughoutAndNoneIsAccepted) {
  const fs::path d = fresh_dir("attack");
  PkiOptions o;
  o.label = "attack-test";  // the expired designer's subject is the designer's exactly: only its dates are wrong
  make_run_pki(d / "pki", o);
  make_run_pki(d / "other_ca");
  const std::time_t now = std::time(nullptr);
  make_identity(d / "pki", "expired_designer", "designer", now - 10 * 86400, now - 9 * 86400, o);
  EXPECT_EQ(read_file(d / "pki" / "expired_designer" / "subject.txt"), read_file(d / "pki" / "designer" / "subject.txt"));
  EXPECT_NE(run_tool({"/usr/bin/openssl", "x509", "-checkend", "0", "-noout", "-in", (d / "pki" / "expired_designer" / "cert.pem").string()},
                     d / "checkend.log"),
            0)
      << "the expired certificate is not expired: " << read_file(d / "checkend.log");
  const int domain = free_domain();
  const std::string run_id = "1818";
  const pid_t twin = start_secure_run(d, domain, run_id);
  ASSERT_GT(twin, 0);
  std::vector<Attack> attacks = {
      {"no credentials", {}, 0, -1, {}},
      {"certificate of another CA", {"--security", (d / "other_ca").string(), "--identity", "designer"}, 0, -1, {}},
      {"expired certificate", {"--security", (d / "pki").string(), "--identity", "expired_designer"}, 6, -1, {}},
      {"valid monitor identity, no write permission on scantwin/filters",
       {"--security", (d / "pki").string(), "--identity", "monitor"}, 7, -1, {}},
      {"valid monitor identity without its own access control",
       {"--security", (d / "pki").string(), "--identity", "monitor", "--no-access-control"}, 0, -1, {}},
  };
  for (std::size_t i = 0; i < attacks.size(); ++i) {
    auto& a = attacks[i];
    std::vector<std::string> argv = {SCANTWIN_DDS_PEER, "attack", "--domain", std::to_string(domain), "--run-id", run_id,
                                     "--duration", "300"};
    argv.insert(argv.end(), a.args.begin(), a.args.end());
    a.log = d / ("attack_" + std::to_string(i) + ".log");
    a.pid = spawn_logged(argv, a.log.string());
    ASSERT_GT(a.pid, 0);
  }
  const int rc = wait_exit(twin, 240s);
  for (auto& a : attacks) {
    kill(a.pid, SIGTERM);
    EXPECT_EQ(wait_exit(a.pid, 20s), a.expected_exit) << a.name << ": " << read_file(a.log);
    if (a.expected_exit == 0) {
      EXPECT_NE(read_file(a.log).find(", 0 readers matched at most"), std::string::npos) << a.name << ": " << read_file(a.log);
    }
    std::printf("attack '%s': %s", a.name.c_str(), read_file(a.log).c_str());
  }
  ASSERT_EQ(rc, 0) << read_file(d / "twin.log");  // the expectations of the default scenario held
  const json report = report_of(d / "run");
  EXPECT_EQ(attacker_sets_in(report), 0u) << "an attacker's filter set reached the twin or the monitor";
  EXPECT_EQ(accepted_ids(report), std::vector<std::uint32_t>{1}) << "the twin accepted exactly the designer's set";
  const std::string twin_log = read_file(d / "run" / "logs" / "stage_sim.log");
  EXPECT_EQ(twin_log.find("accepted filter set 5"), std::string::npos);
  EXPECT_NE(twin_log.find("accepted filter set 1 from 'designer' (identity '/O=ScanTwin/"), std::string::npos) << twin_log;
  EXPECT_NE(read_file(d / "run" / "summary.txt").find("DDS-Security on"), std::string::npos);
}

// The expired certificate as the twin sees it. The attack above ends in its own stack: Fast DDS
// checks its local identity's dates at create_participant (validate_local_identity), so that
// certificate never reaches the wire. Here the attacker's clock is set back 9.5 days (libfaketime,
// monotonic clock untouched) into the expired certificate's window, so its own stack accepts it and
// the handshake reaches the run's processes, which refuse it by their clock. The PKI is made 10 days
// in the past (its CA, identities and permissions valid from then to 20 days ahead), so that at the
// attacker's date everything but the expired certificate is valid for it too. The positive control
// is the PKI's valid designer identity under the same fake clock (with another run id, so the twin
// drops its sets): it matches, so only the date keeps the expired one out.
TEST(SecureRun, AnExpiredCertificateThatReachesTheWireIsRefusedByTheRunInTheHandshake) {
  const fs::path d = fresh_dir("expired");
  // libfaketime preloaded by env (which execs: the pid is the program's, SIGTERM reaches it).
  std::string libfaketime;
  for (const auto& e : fs::directory_iterator("/usr/lib"))
    if (fs::exists(e.path() / "faketime" / "libfaketimeMT.so.1")) libfaketime = (e.path() / "faketime" / "libfaketimeMT.so.1").string();
  ASSERT_FALSE(libfaketime.empty()) << "Debian faketime (setup.sh) missing: no /usr/lib/*/faketime/libfaketimeMT.so.1";
  auto faked = [&](const std::string& offset, std::vector<std::string> argv) {
    std::vector<std::string> a = {"/usr/bin/env", "LD_PRELOAD=" + libfaketime, "FAKETIME=" + offset, "FAKETIME_DONT_FAKE_MONOTONIC=1"};
    a.insert(a.end(), argv.begin(), argv.end());
    return a;
  };
  ASSERT_EQ(run_tool(faked("-10d", {SCANTWIN_TWIN, "security", "init", (d / "pki").string(), "--label", "expired-test"}),
                     d / "init.log"),
            0)
      << read_file(d / "init.log");
  const std::time_t now = std::time(nullptr);
  PkiOptions o;
  o.label = "expired-test";  // the designer's subject exactly: only the dates differ
  make_identity(d / "pki", "expired_designer", "designer", now - 10 * 86400, now - 9 * 86400, o);
  EXPECT_EQ(read_file(d / "pki" / "expired_designer" / "subject.txt"), read_file(d / "pki" / "designer" / "subject.txt"));
  const std::vector<std::string> verify = {"/usr/bin/openssl", "verify", "-CAfile", (d / "pki" / "ca.pem").string()};
  auto verify_at = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = verify;
    a.insert(a.end(), extra.begin(), extra.end());
    a.push_back((d / "pki" / "expired_designer" / "cert.pem").string());
    return run_tool(a, d / "verify.log");
  };
  EXPECT_NE(verify_at({}), 0) << "openssl verifies the 'expired' certificate now";
  EXPECT_NE(read_file(d / "verify.log").find("certificate has expired"), std::string::npos) << read_file(d / "verify.log");
  EXPECT_EQ(verify_at({"-attime", std::to_string(now - 228 * 3600)}), 0)
      << "at the attacker's date the certificate must be valid (only its date is wrong): " << read_file(d / "verify.log");
  const int domain = free_domain();
  const std::string run_id = "1821";
  const pid_t twin = start_secure_run(d, domain, run_id);
  ASSERT_GT(twin, 0);
  struct Faked {
    std::string identity, run_id;
    pid_t pid;
    fs::path log;
  };
  std::vector<Faked> peers = {{"expired_designer", run_id, -1, d / "attack_expired.log"},
                              {"designer", "99", -1, d / "attack_control.log"}};
  for (auto& p : peers) {
    p.pid = spawn_logged(faked("-228h", {SCANTWIN_DDS_PEER, "attack", "--domain", std::to_string(domain), "--run-id", p.run_id,
                                         "--duration", "300", "--security", (d / "pki").string(), "--identity", p.identity}),
                         p.log.string());
    ASSERT_GT(p.pid, 0);
  }
  const int rc = wait_exit(twin, 240s);
  for (auto& p : peers) {
    kill(p.pid, SIGTERM);
    EXPECT_EQ(wait_exit(p.pid, 20s), 0) << p.identity << ": its own stack must accept it at its date: " << read_file(p.log);
    std::printf("faked-clock attack '%s': %s", p.identity.c_str(), read_file(p.log).c_str());
  }
  EXPECT_NE(read_file(peers[0].log).find(", 0 readers matched at most"), std::string::npos) << read_file(peers[0].log);
  std::smatch m;
  const std::string control = read_file(peers[1].log);
  ASSERT_TRUE(std::regex_search(control, m, std::regex(", (\\d+) readers matched at most"))) << control;
  EXPECT_GT(std::stoi(m[1]), 0) << "the control (a valid identity under the same fake clock) was not heard: the test proves nothing";
  ASSERT_EQ(rc, 0) << read_file(d / "twin.log");
  const json report = report_of(d / "run");
  EXPECT_EQ(attacker_sets_in(report), 0u);
  EXPECT_EQ(accepted_ids(report), std::vector<std::uint32_t>{1});
  // The control's sets were heard and dropped for their run id: the monitor counted them.
  EXPECT_GT(report["rejected_samples"]["filters"].get<std::uint64_t>(), 0u);
  EXPECT_NE(read_file(d / "run" / "summary.txt").find("sample of run 99, this run is 1821"), std::string::npos)
      << read_file(d / "run" / "summary.txt");
  // Who refused it: Fast DDS's authentication in the run's processes (the handshake failed), and each
  // process logged the refusal with the identity the peer claimed.
  for (const char* process : {"stage_sim", "designer", "monitor"})
    EXPECT_NE(read_file(d / "run" / "logs" / (std::string(process) + ".log"))
                  .find("claiming identity '/O=ScanTwin/OU=expired-test/CN=designer': authentication failed"),
              std::string::npos)
        << process;
}

// The positive control: the same attack without credentials succeeds against an insecure run.
TEST(SecureRun, TheSameAttackIsAcceptedByAnInsecureRun) {
  const fs::path d = fresh_dir("attack_insecure");
  const int domain = free_domain();
  const std::string run_id = "1819";
  const pid_t twin = start_twin_run({"--insecure", "--domain", std::to_string(domain), "--run-id", run_id, "--run-dir",
                                     (d / "run").string(), "--no-expectations"},
                                    d / "twin.log");
  ASSERT_GT(twin, 0);
  const pid_t peer = spawn_logged({SCANTWIN_DDS_PEER, "attack", "--domain", std::to_string(domain), "--run-id", run_id,
                                   "--duration", "300"},
                                  (d / "attack.log").string());
  ASSERT_GT(peer, 0);
  const int rc = wait_exit(twin, 240s);
  kill(peer, SIGTERM);
  EXPECT_EQ(wait_exit(peer, 20s), 0) << read_file(d / "attack.log");
  // The attacker's sets run instead of the designer's (no unfiltered scan is left for the HTML page:
  // exit 1, or an expectation fails): only that it finished matters here.
  ASSERT_GE(rc, 0) << read_file(d / "twin.log");
  EXPECT_GT(attacker_sets_in(report_of(d / "run")), 0u) << "the insecure run did not hear the attacker: the attack proves nothing";
  EXPECT_NE(read_file(d / "run" / "summary.txt").find("DDS-Security OFF"), std::string::npos);
}

// ---- malformed samples on every topic, during a real run ------------------------------------

namespace {

// `dds_test_peer malformed`'s last lines: topic -> readers matched at most (-1: its own stack
// refused the writer).
std::map<std::string, int> matched_per_topic(const std::string& log) {
  std::map<std::string, int> m;
  const std::regex line("malformed (scantwin/\\w+): (?:(\\d+) samples written, (\\d+) readers matched at most|(writer refused))");
  for (auto it = std::sregex_iterator(log.begin(), log.end(), line); it != std::sregex_iterator(); ++it) {
    EXPECT_TRUE((*it)[4].matched || std::stoull((*it)[2]) > 0) << (*it)[0];
    m[(*it)[1]] = (*it)[4].matched ? -1 : std::stoi((*it)[3]);
  }
  return m;
}

// The topics named in the samples_rejected events of `process` ("...; last: <topic>: <reason>").
std::set<std::string> rejecting_topics(const json& report, const std::string& process) {
  std::set<std::string> t;
  const std::regex last("; last: (scantwin/\\w+): ");
  for (const auto& e : report.at("events")) {
    std::smatch m;
    const std::string text = e.value("text", "");
    if (e.at("process") == process && e.at("event") == "samples_rejected" && std::regex_search(text, m, last)) t.insert(m[1]);
  }
  return t;
}

pid_t start_malformed(int domain, const std::string& run_id, std::vector<std::string> args, const fs::path& log) {
  std::vector<std::string> argv = {SCANTWIN_DDS_PEER, "malformed", "--domain", std::to_string(domain), "--run-id", run_id,
                                   "--duration", "300"};
  argv.insert(argv.end(), args.begin(), args.end());
  return spawn_logged(argv, log.string());
}

int stop_peer(pid_t p, const fs::path& log) {
  kill(p, SIGTERM);
  const int rc = wait_exit(p, 30s);
  std::printf("%s", read_file(log).c_str());
  return rc;
}

}  // namespace

// The malformed-sample guard is the layer under test, so the run is --insecure (under security a
// writer without credentials never matches): a raw Fast DDS writer on every topic of idl/topics.h
// sends, throughout the run, a wrong encapsulation (XCDR2 0x0007), a truncated payload, a
// sequence/string length of 0x7ffffff0, random bytes, a CDR header and noise, and per topic the
// samples that decode but are out of range (NaN, region 5 of 4, 17 filters, unknown enum values,
// axis 9), all with this run's id. Every process stays up (exit 0, not 6 = passed after restarts),
// the default scenario's expectations hold, and each process counted what it dropped.
TEST(MalformedSamples, OnEveryTopicOfAnInsecureRunEveryProcessStaysUpAndTheRunPasses) {
  const fs::path d = fresh_dir("malformed_insecure");
  const int domain = free_domain();
  const std::string run_id = "1822";
  const pid_t twin = start_twin_run({"--insecure", "--domain", std::to_string(domain), "--run-id", run_id, "--run-dir",
                                     (d / "run").string()},
                                    d / "twin.log");
  ASSERT_GT(twin, 0);
  const pid_t peer = start_malformed(domain, run_id, {}, d / "malformed.log");
  ASSERT_GT(peer, 0);
  const int rc = wait_exit(twin, 240s);
  EXPECT_EQ(stop_peer(peer, d / "malformed.log"), 0);
  ASSERT_EQ(rc, 0) << read_file(d / "twin.log");
  // Every reader of the run heard the writer of its topic (rms: no process of the run reads it).
  const std::map<std::string, int> want = {{"scantwin/frf", 2},    {"scantwin/errors", 2}, {"scantwin/filters", 3},
                                           {"scantwin/rms", 0},    {"scantwin/status", 2}, {"scantwin/design_requests", 1}};
  EXPECT_EQ(matched_per_topic(read_file(d / "malformed.log")), want);
  const json report = report_of(d / "run");
  EXPECT_EQ(accepted_ids(report), std::vector<std::uint32_t>{1});
  for (const char* topic : {"errors", "frf", "filters", "status"})
    EXPECT_GT(report["rejected_samples"][topic].get<std::uint64_t>(), 0u) << "the monitor did not count its drops on " << topic;
  EXPECT_EQ(rejecting_topics(report, "stage_sim"), std::set<std::string>{"scantwin/filters"});
  EXPECT_EQ(rejecting_topics(report, "designer"),
            (std::set<std::string>{"scantwin/frf", "scantwin/errors", "scantwin/filters", "scantwin/status", "scantwin/design_requests"}));
  // The report's counts per process and topic (the summary prints them).
  const json& by = report["rejected_samples_by_process"];
  const std::map<std::string, std::set<std::string>> want_by = {
      {"stage_sim", {"filters"}},
      {"designer", {"frf", "errors", "filters", "status", "design_requests"}},
      {"monitor", {"errors", "frf", "filters", "status"}}};
  for (const auto& [process, topics] : want_by) {
    std::set<std::string> got;
    const json counts = by.value(process, json::object());  // items() refers to it
    for (const auto& [topic, n] : counts.items()) {
      EXPECT_GT(n.get<std::uint64_t>(), 0u) << process << " " << topic;
      got.insert(topic);
    }
    EXPECT_EQ(got, topics) << process << ": " << by.dump();
  }
  const std::string summary = read_file(d / "run" / "summary.txt");
  EXPECT_NE(summary.find("Supervision: no process ended before the run did"), std::string::npos) << summary;
  EXPECT_TRUE(std::regex_search(summary, std::regex("  designer: \\d+ on design_requests, \\d+ on errors, \\d+ on filters, \\d+ on frf, \\d+ on status\\n")))
      << summary;
  EXPECT_TRUE(std::regex_search(summary, std::regex("  monitor \\(own readers\\): \\d+ on errors, \\d+ on filters, \\d+ on frf, \\d+ on status\\n")))
      << summary;
}

// The same writer in a secure run, with valid identities of this run's PKI in roles that are not the
// topics' writers: the request tool's identity (its grant: publish scantwin/status and
// scantwin/design_requests) and a second participant holding the monitor's identity (publish
// scantwin/status and scantwin/rms), each with its own access control, so its stack makes only the
// writers its grant allows; and the monitor's identity without its own access control (it makes every
// writer but presents no permissions: the run's processes refuse the participant, nothing matches).
// Only granted topics are heard, and their malformed samples are dropped and counted.
TEST(MalformedSamples, ValidWrongRoleIdentitiesOfASecureRunReachOnlyTheTopicsTheirGrantsAllow) {
  const fs::path d = fresh_dir("malformed_secure");
  make_run_pki(d / "pki");
  const int domain = free_domain();
  const std::string run_id = "1823";
  const pid_t twin = start_secure_run(d, domain, run_id);
  ASSERT_GT(twin, 0);
  const std::string pki = (d / "pki").string();
  struct Peer {
    std::vector<std::string> args;
    std::map<std::string, int> want;  // readers matched per topic, -1: refused by its own stack
    pid_t pid = -1;
    fs::path log;
  };
  std::vector<Peer> peers = {
      {{"--security", pki, "--identity", "request"},
       {{"scantwin/frf", -1}, {"scantwin/errors", -1}, {"scantwin/filters", -1}, {"scantwin/rms", -1}, {"scantwin/status", 2},
        {"scantwin/design_requests", 1}},
       -1,
       {}},
      {{"--security", pki, "--identity", "monitor"},
       {{"scantwin/frf", -1}, {"scantwin/errors", -1}, {"scantwin/filters", -1}, {"scantwin/rms", 0}, {"scantwin/status", 2},
        {"scantwin/design_requests", -1}},
       -1,
       {}},
      {{"--security", pki, "--identity", "monitor", "--no-access-control"},
       {{"scantwin/frf", 0}, {"scantwin/errors", 0}, {"scantwin/filters", 0}, {"scantwin/rms", 0}, {"scantwin/status", 0},
        {"scantwin/design_requests", 0}},
       -1,
       {}},
  };
  for (std::size_t i = 0; i < peers.size(); ++i) {
    peers[i].log = d / ("malformed_" + std::to_string(i) + ".log");
    peers[i].pid = start_malformed(domain, run_id, peers[i].args, peers[i].log);
    ASSERT_GT(peers[i].pid, 0);
  }
  const int rc = wait_exit(twin, 240s);
  for (auto& p : peers) {
    EXPECT_EQ(stop_peer(p.pid, p.log), 0);
    EXPECT_EQ(matched_per_topic(read_file(p.log)), p.want) << p.args.back();
  }
  ASSERT_EQ(rc, 0) << read_file(d / "twin.log");
  const json report = report_of(d / "run");
  EXPECT_EQ(accepted_ids(report), std::vector<std::uint32_t>{1});
  EXPECT_GT(report["rejected_samples"]["status"].get<std::uint64_t>(), 0u);
  for (const char* topic : {"errors", "frf", "filters"})
    EXPECT_EQ(report["rejected_samples"][topic].get<std::uint64_t>(), 0u) << topic << ": no hostile writer may be matched";
  EXPECT_EQ(rejecting_topics(report, "stage_sim"), std::set<std::string>{});
  EXPECT_EQ(rejecting_topics(report, "designer"), (std::set<std::string>{"scantwin/status", "scantwin/design_requests"}));
  EXPECT_NE(read_file(d / "run" / "summary.txt").find("Supervision: no process ended before the run did"), std::string::npos);
}

// ---- runs that cannot cross --------------------------------------------------------------------

TEST(RunIsolation, TwoRunsStartedAtTheSameInstantGetTwoDomainsTwoFoldersAndBothPass) {
  const fs::path d = fresh_dir("two_runs");
  std::vector<pid_t> runs;
  for (int i = 0; i < 2; ++i)
    runs.push_back(spawn_logged({"/bin/sh", "-c", "cd '" + d.string() + "' && exec '" + SCANTWIN_TWIN + "' run '" + kScenario + "'"},
                                (d / ("twin_" + std::to_string(i) + ".log")).string()));
  for (int i = 0; i < 2; ++i) EXPECT_EQ(wait_exit(runs[i], 300s), 0) << read_file(d / ("twin_" + std::to_string(i) + ".log"));
  std::set<std::string> domains;
  std::vector<fs::path> folders;
  for (const auto& e : fs::directory_iterator(d / "runs")) folders.push_back(e.path());
  ASSERT_EQ(folders.size(), 2u);
  for (const auto& f : folders) {
    std::smatch m;
    const std::string cmds = read_file(f / "commands.txt");
    ASSERT_TRUE(std::regex_search(cmds, m, std::regex("# DDS domain (\\d+)"))) << cmds;
    domains.insert(m[1]);
    const json r = report_of(f);
    EXPECT_EQ(r["stream"]["writer_restarts"], 0) << "a second error writer (the other run's) was heard";
    EXPECT_EQ(r["stream"]["sequence_gaps"], 0);
    for (const auto& [topic, n] : r["rejected_samples"].items()) EXPECT_EQ(n, 0) << topic;
    EXPECT_EQ(accepted_ids(r), std::vector<std::uint32_t>{1});
    EXPECT_NE(read_file(f / "summary.txt").find("Received samples rejected (undecodable, out of range, or of another run): none"),
              std::string::npos);
  }
  EXPECT_EQ(domains.size(), 2u) << "both runs on one domain";
}

TEST(RunIsolation, AGivenDomainHeldByAnotherRunIsRefusedWithStatus2) {
  const fs::path d = fresh_dir("held_domain");
  DomainLock held = DomainLock::acquire(-1, 160);
  const pid_t twin = start_twin_run({"--domain", std::to_string(held.domain()), "--run-dir", (d / "run").string()}, d / "twin.log");
  EXPECT_EQ(wait_exit(twin, 60s), 2);
  EXPECT_NE(read_file(d / "twin.log").find("in use by another run"), std::string::npos) << read_file(d / "twin.log");
  EXPECT_FALSE(fs::exists(d / "run" / "commands.txt")) << "a refused run claimed a folder";
}

// A foreign twin (started by hand, so no lock stops it) on the run's domain: with security it holds
// another CA's identity and is never matched; without, its samples carry another run id and every
// reader drops and counts them.
TEST(RunIsolation, AForeignRunForcedOntoTheSameDomainCrossesNothing) {
  const fs::path d = fresh_dir("foreign");
  make_run_pki(d / "foreign_pki");
  for (const bool secure : {true, false}) {
    const fs::path run = d / (secure ? "secure" : "insecure");
    const int domain = free_domain();
    std::vector<std::string> args = {"--domain", std::to_string(domain), "--run-id", "7001", "--run-dir", run.string()};
    if (!secure) args.push_back("--insecure");
    const pid_t twin = start_twin_run(args, d / "twin.log");
    ASSERT_GT(twin, 0);
    std::vector<std::string> foreign = {SCANTWIN_STAGE_SIM, "serve", "--scenario", kScenario, "--domain",
                                        std::to_string(domain), "--run-id", "7002", "--speed", "max"};
    if (secure) {
      foreign.insert(foreign.end(), {"--security", (d / "foreign_pki").string()});
    } else {
      foreign.push_back("--insecure");
    }
    const pid_t other = spawn_logged(foreign, (d / (secure ? "foreign_secure.log" : "foreign_insecure.log")).string());
    ASSERT_GT(other, 0);
    const int rc = wait_exit(twin, 240s);
    kill(other, SIGTERM);
    wait_exit(other, 30s);
    ASSERT_EQ(rc, 0) << (secure ? "secure" : "insecure") << ": " << read_file(d / "twin.log");
    const json r = report_of(run);
    EXPECT_EQ(r["stream"]["writer_restarts"], 0) << "the foreign twin's error stream was heard";
    EXPECT_EQ(r["stream"]["sequence_gaps"], 0);
    EXPECT_EQ(accepted_ids(r), std::vector<std::uint32_t>{1});
    const std::string foreign_log = read_file(d / (secure ? "foreign_secure.log" : "foreign_insecure.log"));
    EXPECT_EQ(foreign_log.find("accepted filter set"), std::string::npos) << "our designer's set reached the foreign twin";
    if (!secure) {
      // Heard but dropped: the monitor's own readers counted the foreign FRF and chunks.
      EXPECT_GT(r["rejected_samples"]["errors"].get<std::uint64_t>(), 0u);
      EXPECT_NE(read_file(run / "summary.txt").find("sample of run 7002, this run is 7001"), std::string::npos)
          << read_file(run / "summary.txt");
    } else {
      for (const auto& [topic, n] : r["rejected_samples"].items()) EXPECT_EQ(n, 0) << topic << ": never even matched";
    }
  }
}

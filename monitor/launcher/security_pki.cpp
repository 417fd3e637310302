#include "monitor/launcher/security_pki.h"
#include "monitor/launcher/process.h"

#include <CLI/CLI.hpp>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "idl/app/cli.h"
#include "idl/security_policy.h"
#include "twin/format.h"

namespace scantwin::monitor {

namespace fs = std::filesystem;

void PkiOptions::validate() const {
  if (openssl.empty()) throw std::invalid_argument("security: empty openssl path");
  if (access(openssl.c_str(), X_OK) != 0)
    throw std::invalid_argument("security: openssl executable '" + openssl + "' not found (Debian package openssl)");
  if (!(valid_days > 0.0) || !std::isfinite(valid_days) || valid_days > 3650)
    throw std::invalid_argument("security: validity must be in (0, 3650] days");
}

namespace {

// Runs openssl with `args` (stdout+stderr to DIR/openssl.log); throws naming `step` and the log's
// last line on failure.
void openssl(const PkiOptions& o, const fs::path& dir, const std::string& step, std::vector<std::string> args) {
  args.insert(args.begin(), o.openssl);
  const fs::path log = dir / "openssl.log";
  const pid_t pid = spawn_logged(args, log);
  int st = 0;
  while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(st) && WEXITSTATUS(st) == 0) return;
  std::ifstream f(log);
  std::string line, last;
  while (std::getline(f, line))
    if (!line.empty()) last = line;
  throw std::runtime_error("security: openssl " + step + " failed: " + (last.empty() ? "no message" : last));
}

std::string read_all(const fs::path& p) {
  std::ifstream f(p);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

// The ISO 8601 UTC form the DDS-Security permissions document uses, and openssl ca's form.
std::string xml_time(std::time_t t) { return format_utc(t, "%Y-%m-%dT%H:%M:%S"); }
std::string ca_time(std::time_t t) { return format_utc(t, "%Y%m%d%H%M%SZ"); }

std::string xml_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '&') o += "&amp;";
    else if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else o += c;
  }
  return o;
}

// openssl's configuration of the run's CA: its database in DIR/ca/, identities without CA rights.
void write_ca_config(const fs::path& dir) {
  fs::create_directories(dir / "ca");
  std::ofstream(dir / "ca" / "index.txt");
  std::ofstream(dir / "ca" / "serial") << "1000\n";
  std::ofstream f(dir / "ca" / "openssl.cnf");
  f << "# The run's CA (monitor/launcher/security_pki.cpp)\n"
    << "[ ca ]\ndefault_ca = run_ca\n"
    << "[ run_ca ]\ndir = " << fs::absolute(dir).string() << "\n"
    << "database = $dir/ca/index.txt\nnew_certs_dir = $dir/ca\nserial = $dir/ca/serial\n"
    << "certificate = $dir/ca.pem\nprivate_key = $dir/ca_key.pem\ndefault_md = sha256\n"
    << "policy = policy_any\nemail_in_dn = no\nunique_subject = no\ncopy_extensions = none\n"
    << "x509_extensions = identity_ext\n"
    << "[ policy_any ]\norganizationName = optional\norganizationalUnitName = optional\ncommonName = supplied\n"
    << "[ identity_ext ]\nbasicConstraints = critical, CA:FALSE\n"
    << "keyUsage = critical, digitalSignature, keyAgreement\nsubjectKeyIdentifier = hash\n"
    << "authorityKeyIdentifier = keyid\n"
    << "[ ca_ext ]\nbasicConstraints = critical, CA:TRUE\nkeyUsage = critical, keyCertSign, cRLSign, digitalSignature\n"
    << "subjectKeyIdentifier = hash\n"
    << "[ req ]\ndistinguished_name = req_dn\nprompt = no\n[ req_dn ]\nCN = unused\n";
}

std::string subject(const std::string& label, const std::string& cn) { return "/O=ScanTwin/OU=" + label + "/CN=" + cn; }

void genkey(const PkiOptions& o, const fs::path& dir, const fs::path& key) {
  openssl(o, dir, "genpkey " + key.filename().string(),
          {"genpkey", "-algorithm", "EC", "-pkeyopt", "ec_paramgen_curve:P-256", "-out", key.string()});
  ::chmod(key.c_str(), 0600);
}

// The governance document (DDS-Security 1.1, element order as Fast DDS 2.9 parses it).
std::string governance_xml() {
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<!-- ScanTwin run governance (monitor/launcher/security_pki.cpp): nothing without authentication,\n"
    << "     discovery and liveliness encrypted, every topic's data encrypted (AES-GCM: authenticated) and\n"
    << "     its metadata signed, read and write access control on every topic. -->\n"
    << "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_governance.xsd\">\n"
    << "  <domain_access_rules>\n    <domain_rule>\n"
    << "      <domains><id_range><min>0</min><max>232</max></id_range></domains>\n"
    << "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
    << "      <enable_join_access_control>true</enable_join_access_control>\n"
    << "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
    << "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
    << "      <rtps_protection_kind>NONE</rtps_protection_kind>\n"
    << "      <topic_access_rules>\n        <topic_rule>\n"
    << "          <topic_expression>*</topic_expression>\n"
    << "          <enable_discovery_protection>true</enable_discovery_protection>\n"
    << "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
    << "          <enable_read_access_control>true</enable_read_access_control>\n"
    << "          <enable_write_access_control>true</enable_write_access_control>\n"
    << "          <metadata_protection_kind>SIGN</metadata_protection_kind>\n"
    << "          <data_protection_kind>ENCRYPT</data_protection_kind>\n"
    << "        </topic_rule>\n      </topic_access_rules>\n"
    << "    </domain_rule>\n  </domain_access_rules>\n</dds>\n";
  return x.str();
}

void topic_list(std::ostringstream& x, const char* what, const std::vector<std::string>& topics) {
  if (topics.empty()) return;
  x << "        <" << what << ">\n          <topics>\n";
  for (const auto& t : topics) x << "            <topic>" << xml_escape(t) << "</topic>\n";
  x << "          </topics>\n        </" << what << ">\n";
}

// One grant per role: what topic_grants() lets it publish and subscribe; everything else denied.
std::string permissions_xml(const fs::path& dir, std::time_t from, std::time_t to) {
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<!-- ScanTwin run permissions (monitor/launcher/security_pki.cpp, from idl/security_policy.h). -->\n"
    << "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_permissions.xsd\">\n"
    << "  <permissions>\n";
  for (const char* role : net::kSecurityRoles) {
    std::string sn = read_all(dir / role / "subject.txt");
    sn = sn.substr(0, sn.find('\n'));
    x << "    <grant name=\"scantwin_" << role << "\">\n"
      << "      <subject_name>" << xml_escape(sn)
      << "</subject_name>\n"
      << "      <validity><not_before>" << xml_time(from) << "</not_before><not_after>" << xml_time(to)
      << "</not_after></validity>\n"
      << "      <allow_rule>\n        <domains><id_range><min>0</min><max>232</max></id_range></domains>\n";
    topic_list(x, "publish", net::topics_of_role(role, true));
    topic_list(x, "subscribe", net::topics_of_role(role, false));
    x << "      </allow_rule>\n      <default>DENY</default>\n    </grant>\n";
  }
  x << "  </permissions>\n</dds>\n";
  return x.str();
}

void sign(const PkiOptions& o, const fs::path& dir, const std::string& name) {
  openssl(o, dir, "smime -sign " + name + ".xml",
          {"smime", "-sign", "-in", (dir / (name + ".xml")).string(), "-text", "-out", (dir / (name + ".p7s")).string(),
           "-signer", (dir / "ca.pem").string(), "-inkey", (dir / "ca_key.pem").string()});
}

std::string default_label() { return "scantwin " + format_utc(std::time(nullptr), "%Y%m%dT%H%M%SZ") + " " + std::to_string(getpid()); }

}  // namespace

void make_identity(const fs::path& dir, const std::string& name, const std::string& role, std::time_t not_before,
                   std::time_t not_after, const PkiOptions& o) {
  const std::string label = o.label.empty() ? default_label() : o.label;
  const fs::path id = dir / name;
  fs::create_directories(id);
  genkey(o, dir, id / "key.pem");
  openssl(o, dir, "req " + name,
          {"req", "-new", "-config", (dir / "ca" / "openssl.cnf").string(), "-key", (id / "key.pem").string(), "-subj",
           subject(label, role), "-out", (id / "request.csr").string()});
  openssl(o, dir, "ca " + name,
          {"ca", "-batch", "-notext", "-config", (dir / "ca" / "openssl.cnf").string(), "-in",
           (id / "request.csr").string(), "-out", (id / "cert.pem").string(), "-startdate", ca_time(not_before),
           "-enddate", ca_time(not_after)});
  openssl(o, dir, "x509 -subject " + name,
          {"x509", "-in", (id / "cert.pem").string(), "-noout", "-subject", "-nameopt", "RFC2253", "-out",
           (id / "subject.raw").string()});
  std::string s = read_all(id / "subject.raw");
  fs::remove(id / "subject.raw");
  if (s.rfind("subject=", 0) == 0) s = s.substr(8);
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  std::ofstream(id / "subject.txt") << s << "\n";
}

void make_run_pki(const fs::path& dir, const PkiOptions& options) {
  options.validate();
  std::error_code ec;
  if (fs::exists(dir, ec) && (!fs::is_directory(dir, ec) || !fs::is_empty(dir, ec)))
    throw std::invalid_argument("security: " + dir.string() + " exists and is not an empty folder (a PKI is never overwritten)");
  fs::create_directories(dir);
  ::chmod(dir.c_str(), 0700);
  PkiOptions o = options;
  if (o.label.empty()) o.label = default_label();
  const std::time_t now = std::time(nullptr);
  const std::time_t from = now - 3600, to = now + static_cast<std::time_t>(o.valid_days * 86400.0);
  write_ca_config(dir);
  genkey(o, dir, dir / "ca_key.pem");
  openssl(o, dir, "req -x509 (CA)",
          {"req", "-x509", "-new", "-config", (dir / "ca" / "openssl.cnf").string(), "-extensions", "ca_ext", "-key",
           (dir / "ca_key.pem").string(), "-subj", subject(o.label, "ScanTwin run CA"), "-sha256", "-days",
           std::to_string(static_cast<long>(std::ceil(o.valid_days)) + 1), "-out", (dir / "ca.pem").string()});
  for (const char* role : net::kSecurityRoles) make_identity(dir, role, role, from, to, o);
  std::ofstream(dir / "governance.xml") << governance_xml();
  std::ofstream(dir / "permissions.xml") << permissions_xml(dir, from, to);
  sign(o, dir, "governance");
  sign(o, dir, "permissions");
}

int security_main(int argc, char** argv) {
  CLI::App app{"twin security: the DDS-Security PKI of a run (CA, one identity per role, signed governance and permissions)",
               "twin security"};
  app.require_subcommand(1);
  std::string dir;
  PkiOptions o;
  CLI::App* init = app.add_subcommand("init", "Make a new PKI in DIR (missing or empty) with Debian's openssl");
  init->add_option("DIR", dir, "the folder to make")->required();
  init->add_option("--days", o.valid_days, "validity of the identities and permissions, days (default 30)");
  init->add_option("--openssl", o.openssl, "openssl executable (default /usr/bin/openssl)");
  init->add_option("--label", o.label, "organizational unit of every subject (default: scantwin <UTC time> <pid>)");
  if (const auto rc = cli::parse(app, argc, argv, "twin security")) return *rc;
  return cli::guarded("twin security init", [&] {
    make_run_pki(dir, o);
    std::printf("twin security init: PKI in %s (CA ca.pem; identities %s; governance.p7s, permissions.p7s)\n",
                dir.c_str(), "stage_sim, designer, monitor, request");
    return 0;
  });
}

}  // namespace scantwin::monitor

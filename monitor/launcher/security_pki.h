// A run's DDS-Security PKI, made with Debian's openssl (run as a process: this is the app edge;
// no openssl library call anywhere in ScanTwin): `twin security init DIR`, and `twin run` (afresh
// in every run folder unless --security DIR).
//
// DIR (layout: security_files() in idl/security_policy.h):
//   ca.pem, ca_key.pem        the run's CA: identity CA and permissions CA (EC P-256, SHA-256)
//   <role>/cert.pem, key.pem  one identity per role (stage_sim, designer, monitor, request),
//                             subject /O=ScanTwin/OU=<label>/CN=<role>, signed by the CA
//   <role>/subject.txt        its subject in RFC 2253 form, as the permissions document names it
//   governance.xml, .p7s      discovery, liveliness and every topic's data protected (data
//                             ENCRYPT = AES-GCM, authenticated; metadata SIGN), unauthenticated
//                             participants not allowed, join and read/write access control on
//   permissions.xml, .p7s     one grant per role from topic_grants() (idl/security_policy.h),
//                             default DENY
//   the .p7s files are S/MIME (openssl smime -sign -text) by the CA, as Fast DDS reads them.
// Keys are written 0600. Nothing of it leaves DIR.
#pragma once

#include <ctime>
#include <filesystem>
#include <string>

namespace scantwin::monitor {

struct PkiOptions {
  std::string openssl = "/usr/bin/openssl";  // Debian's openssl executable
  std::string label;                // the OU of every subject (default: "scantwin <UTC time>")
  double valid_days = 30;           // identities, permissions and CA: from 1 h ago to this many days ahead
  void validate() const;            // throws std::invalid_argument
};

// Makes the PKI in `dir`, which must be missing or empty (std::invalid_argument otherwise: a PKI is
// never overwritten). Throws std::runtime_error naming the openssl step that failed and its message.
void make_run_pki(const std::filesystem::path& dir, const PkiOptions& options = {});

// One more identity `name` (a sub-folder of `dir`: name/cert.pem, key.pem, subject.txt) with the
// common name `role`, signed by dir's CA and valid from `not_before` to `not_after` (UTC seconds):
// e.g. an expired certificate of a valid role, for the hostile-peer tests.
void make_identity(const std::filesystem::path& dir, const std::string& name, const std::string& role,
                   std::time_t not_before, std::time_t not_after, const PkiOptions& options = {});

// `twin security init DIR [--days N] [--openssl EXE]`: exit status 0, 2 bad flag or DIR not empty,
// 1 openssl failed.
int security_main(int argc, char** argv);

}  // namespace scantwin::monitor

// Who wrote a received sample, as the receiving bus knows it from DDS-Security (idl/security_policy.h).
// Pure C++, part of the message layer: FilterSetMsg carries one, filled in by the receiving bus.
#pragma once

#include <string>
#include <string_view>

namespace scantwin::net {

// The value of the CN attribute of a certificate subject, in either form Fast DDS or openssl print
// it: RFC 2253 ("CN=designer,OU=...,O=ScanTwin") or one-line ("/O=ScanTwin/OU=.../CN=designer").
// Empty when there is none.
inline std::string subject_common_name(std::string_view subject) {
  for (std::size_t i = 0; i + 3 <= subject.size(); ++i) {
    if (subject.compare(i, 3, "CN=") != 0) continue;
    if (i > 0 && subject[i - 1] != ',' && subject[i - 1] != '/' && subject[i - 1] != ' ') continue;
    std::size_t end = i + 3;
    while (end < subject.size() && subject[end] != ',' && subject[end] != '/') ++end;
    return std::string(subject.substr(i + 3, end - i - 3));
  }
  return {};
}

// Who wrote a received sample, as the receiving bus knows it from the writing participant's
// authentication (never from the sample's own fields).
struct SampleSender {
  bool secure = false;         // the receiving bus runs DDS-Security (false: --insecure, in-process bus)
  bool authenticated = false;  // the writer's participant passed DDS-Security authentication
  std::string subject;         // its identity certificate's subject (empty when not authenticated)
  std::string role() const { return subject_common_name(subject); }
  std::string describe() const {
    if (authenticated) return "identity '" + subject + "'";
    return secure ? "an unauthenticated participant" : "an unauthenticated participant (insecure bus)";
  }
};

}  // namespace scantwin::net

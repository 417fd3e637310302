#include "designer/app/request_command.h"

#include <CLI/CLI.hpp>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <ctime>

#include "designer/node/design_request.h"
#include "twin/axes.h"
#include "idl/app/cli.h"
#ifdef SCANTWIN_HAVE_DDS
#include "idl/fastdds/dds_cli.h"
#endif

namespace scantwin::designer {

int run_designer_request(int argc, char** argv) {
  cli::DdsFlags dds;
  std::string axis, reason;
  double omega = 0.0, timeout_s = 120.0;
  CLI::App app{"designer request: ask the running `designer serve` to design again now (from the last complete scan, "
               "or the next one) and wait for the result",
               "designer request"};
  cli::add_dds_flags(app, dds);
  app.add_option("--axis", axis, "axis to design: x y tz z tx ty (default: the designer's own --axis)");
  app.add_option("--omega", omega, "filter frequency omega in rad/s (default: the peak of the error spectrum)");
  app.add_option("--reason", reason, "free text shown in the designer's status line");
  app.add_option("--timeout", timeout_s, "seconds to wait for a designer and its answer (default 120)");
  if (const auto rc = cli::parse(app, argc, argv, "designer request")) return *rc;
  net::DesignRequestMsg rq;
  if (!axis.empty()) {
    const auto a = axis_index(axis);
    if (!a) {
      std::fprintf(stderr, "designer request: --axis: unknown axis '%s' (expected one of x y tz z tx ty)\n", axis.c_str());
      return 2;
    }
    rq.axis = *a;
  }
  if (!std::isfinite(omega) || omega < 0.0) {
    std::fprintf(stderr, "designer request: --omega: expected a frequency >= 0 rad/s (0 = from the spectrum)\n");
    return 2;
  }
  if (!(timeout_s > 0.0) || !std::isfinite(timeout_s)) {
    std::fprintf(stderr, "designer request: --timeout: expected seconds > 0\n");
    return 2;
  }
  rq.omega_rad_s = omega;
  rq.reason = reason;
  rq.requester = "designer-request-" + std::to_string(getpid());
  // Unique enough across requesters and restarts: the designer's answer names id and requester.
  rq.request_id = static_cast<std::uint32_t>(std::time(nullptr)) ^ (static_cast<std::uint32_t>(getpid()) << 16);
#ifndef SCANTWIN_HAVE_DDS
  std::fprintf(stderr, "designer request: this build has no DDS (configure with -DSCANTWIN_WITH_DDS=ON)\n");
  return 2;
#else
  std::unique_ptr<net::Bus> bus;
  try {
    bus = net::make_fastdds_bus(cli::bus_options(dds, "designer-request"));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "designer request: %s\n", e.what());
    return 1;
  }
  const RequestOutcome r =
      request_design(*bus, rq, std::chrono::milliseconds(static_cast<long long>(timeout_s * 1000.0)));
  switch (r.kind) {
    case RequestOutcome::Kind::published:
      std::printf("%s\n", r.text.c_str());
      return 0;
    case RequestOutcome::Kind::failed:
      std::fprintf(stderr, "designer request: %s\n", r.text.c_str());
      return 3;
    default:
      std::fprintf(stderr, "designer request: %s\n", r.text.c_str());
      return 4;
  }
#endif
}

}  // namespace scantwin::designer

// The live page's HTTP edge (docs/live-monitor.md): `monitor --http ADDR:PORT` serves, read-only,
//   GET /             the page (self-contained: its script and style come from this server only,
//                     Content-Security-Policy forbids every other origin)
//   GET /live.js      the page's script
//   GET /api/state    the monitor's live state (monitor/node/live_view.h), JSON
//   GET /api/events   the same as server-sent events: "event: state" with the whole state on every
//                     change, a comment line every 10 s otherwise
// Nothing else: other paths are 404, other methods 405 (no endpoint changes anything). Loopback by
// default; a non-loopback address needs allow_remote (--http-allow-remote) and is warned about.
// With a loopback address, requests whose Host header is not this loopback address are refused
// (403): a web page elsewhere cannot read the state through DNS rebinding.
#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <thread>

#include "monitor/node/live_view.h"

namespace scantwin::monitor {

struct HttpEndpoint {
  std::string host;  // numeric IPv4 or IPv6 address
  int port = 0;      // 0: any free port (the server's port() says which)
  bool loopback = true;
  std::string url() const;  // http://HOST:PORT/ (IPv6 in brackets)
};

// "PORT" (127.0.0.1), "IPv4:PORT", "[IPv6]:PORT". Throws std::invalid_argument with one line that
// names `flag` and the value: not a number, port out of 0..65535, not a numeric IP address, or not
// loopback without allow_remote.
HttpEndpoint parse_http_endpoint(const std::string& text, bool allow_remote, const std::string& flag = "--http");

// Whether `ep` can be bound now (a socket bound and closed again); throws std::invalid_argument
// "--http 127.0.0.1:8080: cannot listen: Address already in use" otherwise.
void check_http_endpoint_free(const HttpEndpoint& ep, const std::string& flag = "--http");

class LiveHttpServer {
 public:
  // Binds at once (throws std::invalid_argument as check_http_endpoint_free) and serves from a
  // thread of its own until stop() or destruction.
  LiveHttpServer(LiveView& view, HttpEndpoint endpoint);
  ~LiveHttpServer();
  LiveHttpServer(const LiveHttpServer&) = delete;
  LiveHttpServer& operator=(const LiveHttpServer&) = delete;
  int port() const { return port_; }
  std::string url() const;
  // Waits (at most `timeout`) until every open event stream has sent the latest state and every
  // page whose stream ended in the last 3.5 s has come back and got it: the final numbers reach the
  // pages before the monitor exits, also a page that was reconnecting when the run ended.
  void drain(std::chrono::milliseconds timeout);
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  LiveView& view_;
  HttpEndpoint ep_;
  int port_ = 0;
  std::thread thread_;
};

// The page and its script (live_page.cpp).
const std::string& live_page_html();
const std::string& live_page_js();

}  // namespace scantwin::monitor

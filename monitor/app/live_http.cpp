#include "monitor/app/live_http.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <deque>
#include <map>
#include <mutex>
#include <stdexcept>

#include <httplib.h>

namespace scantwin::monitor {

namespace {

std::string shown(const std::string& flag, const std::string& value) { return flag + " " + value; }

bool is_loopback(const std::string& host, bool v6) {
  if (v6) {
    in6_addr a{};
    return inet_pton(AF_INET6, host.c_str(), &a) == 1 && IN6_IS_ADDR_LOOPBACK(&a);
  }
  in_addr a{};
  return inet_pton(AF_INET, host.c_str(), &a) == 1 && (ntohl(a.s_addr) >> 24) == 127;  // 127.0.0.0/8
}

std::string host_port(const HttpEndpoint& ep, int port) {
  const bool v6 = ep.host.find(':') != std::string::npos;
  return (v6 ? "[" + ep.host + "]" : ep.host) + ":" + std::to_string(port);
}

}  // namespace

std::string HttpEndpoint::url() const { return "http://" + host_port(*this, port) + "/"; }

HttpEndpoint parse_http_endpoint(const std::string& text, bool allow_remote, const std::string& flag) {
  HttpEndpoint ep;
  std::string port_text = text;
  ep.host = "127.0.0.1";
  if (!text.empty() && text.front() == '[') {
    const auto close = text.find(']');
    if (close == std::string::npos || close + 1 >= text.size() || text[close + 1] != ':')
      throw std::invalid_argument(shown(flag, text) + ": expected [IPv6]:PORT");
    ep.host = text.substr(1, close - 1);
    port_text = text.substr(close + 2);
  } else if (const auto colon = text.rfind(':'); colon != std::string::npos) {
    ep.host = text.substr(0, colon);
    port_text = text.substr(colon + 1);
  }
  if (port_text.empty() || port_text.size() > 5 || port_text.find_first_not_of("0123456789") != std::string::npos)
    throw std::invalid_argument(shown(flag, text) + ": the port '" + port_text + "' is not a number 0..65535 " +
                                "(expected PORT, IPv4:PORT or [IPv6]:PORT)");
  ep.port = std::stoi(port_text);
  if (ep.host == "localhost") ep.host = "127.0.0.1";  // the one name taken: no resolver asked
  if (ep.port > 65535) throw std::invalid_argument(shown(flag, text) + ": port " + port_text + " out of range 0..65535");
  const bool v6 = ep.host.find(':') != std::string::npos;
  unsigned char buf[sizeof(in6_addr)];
  if (inet_pton(v6 ? AF_INET6 : AF_INET, ep.host.c_str(), buf) != 1)
    throw std::invalid_argument(shown(flag, text) + ": '" + ep.host +
                                "' is not a numeric IP address or localhost (e.g. 127.0.0.1:8080; host names are not resolved)");
  ep.loopback = is_loopback(ep.host, v6);
  if (!ep.loopback && !allow_remote)
    throw std::invalid_argument(shown(flag, text) + ": " + ep.host +
                                " is not a loopback address; the page shows this machine's controller state to "
                                "anyone who reaches it: add --http-allow-remote to serve it there anyway");
  return ep;
}

void check_http_endpoint_free(const HttpEndpoint& ep, const std::string& flag) {
  const bool v6 = ep.host.find(':') != std::string::npos;
  const int fd = ::socket(v6 ? AF_INET6 : AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error("socket(): " + std::string(std::strerror(errno)));
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);  // as the server does: TIME_WAIT is no conflict
  int rc = 0;
  if (v6) {
    sockaddr_in6 a{};
    a.sin6_family = AF_INET6;
    a.sin6_port = htons(static_cast<std::uint16_t>(ep.port));
    inet_pton(AF_INET6, ep.host.c_str(), &a.sin6_addr);
    rc = ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  } else {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(ep.port));
    inet_pton(AF_INET, ep.host.c_str(), &a.sin_addr);
    rc = ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  }
  const int err = errno;
  ::close(fd);
  if (rc != 0)
    throw std::invalid_argument(shown(flag, host_port(ep, ep.port)) + ": cannot listen: " + std::strerror(err));
}

struct LiveHttpServer::Impl {
  httplib::Server svr;
  std::mutex m;
  std::condition_variable cv;
  // An open event stream. A write into a connection the page has closed still succeeds (the kernel
  // takes it; the peer's reset comes back after it), so a version counts as delivered only when a
  // later write on the same stream, at least kConfirmAfter after it, succeeded too.
  struct Stream {
    std::uint64_t sent = 0;       // the version last written
    std::uint64_t confirmed = 0;  // the version known to have reached a live connection
    std::chrono::steady_clock::time_point sent_at{};
  };
  static constexpr std::chrono::milliseconds kConfirmAfter{150};
  std::map<int, Stream> streams;
  // Streams that ended while the run went on, oldest first: their page's EventSource comes back
  // after the "retry:" interval (2 s) and then takes one of these. drain() waits for such pages
  // too: the final state must reach a page that was between two connections when the run ended.
  std::deque<std::chrono::steady_clock::time_point> dropped;
  int next_id = 0;
};

LiveHttpServer::LiveHttpServer(LiveView& view, HttpEndpoint endpoint)
    : impl_(std::make_unique<Impl>()), view_(view), ep_(std::move(endpoint)) {
  check_http_endpoint_free(ep_);  // the reason in words when the port is taken
  httplib::Server& svr = impl_->svr;
  svr.set_default_headers({
      {"Cache-Control", "no-store"},
      {"X-Content-Type-Options", "nosniff"},
      {"Referrer-Policy", "no-referrer"},
      // Nothing but this server: no CDN, no font, no image from elsewhere; no framing.
      {"Content-Security-Policy",
       "default-src 'none'; script-src 'self'; style-src 'self' 'unsafe-inline'; connect-src 'self'; "
       "img-src 'self' data:; base-uri 'none'; form-action 'none'; frame-ancestors 'none'"},
  });
  // Host check (DNS rebinding) and read-only: only GET and HEAD.
  svr.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    if (req.method != "GET" && req.method != "HEAD") {
      res.status = 405;
      res.set_header("Allow", "GET, HEAD");
      res.set_content("read-only: GET only\n", "text/plain");
      return httplib::Server::HandlerResponse::Handled;
    }
    if (ep_.loopback) {
      const std::string host = req.get_header_value("Host");
      const std::string p = ":" + std::to_string(port_);
      if (host != host_port(ep_, port_) && host != "localhost" + p && host != "127.0.0.1" + p && host != "[::1]" + p) {
        res.status = 403;
        res.set_content("Host '" + host + "' is not this loopback server\n", "text/plain");
        return httplib::Server::HandlerResponse::Handled;
      }
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  svr.Get("/", [](const httplib::Request&, httplib::Response& res) {
    res.set_content(live_page_html(), "text/html; charset=utf-8");
  });
  svr.Get("/live.js", [](const httplib::Request&, httplib::Response& res) {
    res.set_content(live_page_js(), "text/javascript; charset=utf-8");
  });
  svr.Get("/api/state", [this](const httplib::Request&, httplib::Response& res) {
    const LiveView::Snapshot s = view_.snapshot();
    if (s.version == 0) {
      res.status = 503;
      res.set_header("Retry-After", "1");
      res.set_content("{\"error\":\"no state yet\"}", "application/json");
      return;
    }
    res.set_header("X-Scantwin-Version", std::to_string(s.version));
    res.set_content(s.json, "application/json");
  });
  svr.Get("/api/events", [this](const httplib::Request&, httplib::Response& res) {
    int id = 0;
    {
      std::lock_guard<std::mutex> lk(impl_->m);
      id = impl_->next_id++;
      impl_->streams[id] = Impl::Stream{};
      if (!impl_->dropped.empty()) impl_->dropped.pop_front();  // a page came back
    }
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, id, first = true](std::size_t, httplib::DataSink& sink) mutable {
          if (first) {
            const std::string retry = "retry: 2000\n\n";  // the browser reconnects after 2 s
            if (!sink.write(retry.data(), retry.size())) return false;
            first = false;
          }
          Impl::Stream st;
          {
            std::lock_guard<std::mutex> lk(impl_->m);
            st = impl_->streams[id];
          }
          // A version not yet confirmed: write again soon (a comment line if nothing is new).
          const auto wait = st.confirmed < st.sent ? Impl::kConfirmAfter : std::chrono::milliseconds(10000);
          const LiveView::Snapshot s = view_.wait_newer(st.sent, wait);
          if (view_.closed()) return false;
          const auto now = std::chrono::steady_clock::now();
          std::string out;
          if (s.version > st.sent)
            out = "id: " + std::to_string(s.version) + "\nevent: state\ndata: " + s.json + "\n\n";
          else
            out = ": alive\n\n";
          if (!sink.is_writable() || !sink.write(out.data(), out.size())) return false;
          {
            std::lock_guard<std::mutex> lk(impl_->m);
            auto& cur = impl_->streams[id];
            if (now - cur.sent_at >= Impl::kConfirmAfter) cur.confirmed = cur.sent;
            if (s.version > cur.sent) {
              cur.sent = s.version;
              cur.sent_at = now;
            }
          }
          impl_->cv.notify_all();
          return true;
        },
        [this, id](bool) {
          {
            std::lock_guard<std::mutex> lk(impl_->m);
            impl_->streams.erase(id);
            if (!view_.closed()) impl_->dropped.push_back(std::chrono::steady_clock::now());
          }
          impl_->cv.notify_all();
        });
  });
  svr.set_error_handler([](const httplib::Request&, httplib::Response& res) {
    if (res.status == 404) res.set_content("not found: /, /live.js, /api/state, /api/events\n", "text/plain");
  });
  if (ep_.port == 0) {
    port_ = svr.bind_to_any_port(ep_.host);
    if (port_ <= 0) throw std::invalid_argument(shown("--http", ep_.host + ":0") + ": cannot listen");
  } else {
    if (!svr.bind_to_port(ep_.host, ep_.port))
      throw std::invalid_argument(shown("--http", host_port(ep_, ep_.port)) + ": cannot listen");
    port_ = ep_.port;
  }
  thread_ = std::thread([this] { impl_->svr.listen_after_bind(); });
}

std::string LiveHttpServer::url() const { return "http://" + host_port(ep_, port_) + "/"; }

void LiveHttpServer::drain(std::chrono::milliseconds timeout) {
  using Clock = std::chrono::steady_clock;
  // A page whose stream ended less than this long ago is expected back (retry: 2 s, plus a slow,
  // loaded machine's reconnect); one that ended earlier was closed.
  constexpr auto kComesBackWithin = std::chrono::milliseconds(3500);
  const std::uint64_t want = view_.snapshot().version;
  const auto end = Clock::now() + timeout;
  std::unique_lock<std::mutex> lk(impl_->m);
  while (true) {
    const auto now = Clock::now();
    while (!impl_->dropped.empty() && now - impl_->dropped.front() > kComesBackWithin) impl_->dropped.pop_front();
    bool done = impl_->dropped.empty();
    for (const auto& [id, st] : impl_->streams)
      if (st.confirmed < want) done = false;
    if (done || now >= end) return;
    // Woken by every stream that sends or ends; the 100 ms tick ages the dropped ones.
    impl_->cv.wait_for(lk, std::min<Clock::duration>(end - now, std::chrono::milliseconds(100)));
  }
}

void LiveHttpServer::stop() {
  view_.close();  // wakes every event stream: they end
  impl_->svr.stop();
  if (thread_.joinable()) thread_.join();
}

LiveHttpServer::~LiveHttpServer() { stop(); }

}  // namespace scantwin::monitor

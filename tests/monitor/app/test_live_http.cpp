// The live page's HTTP edge without a browser: the JSON and server-sent-event endpoints against the
// LiveView they serve, read-only methods, the Host check, the --http parser's one-line errors, a taken
// port, and that the page references nothing outside the monitor. Real sockets on 127.0.0.1 (no DDS).
#include <gtest/gtest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <regex>
#include <string>
#include <thread>

#include "monitor/app/live_http.h"
#include "tests/support/error_text.h"

using namespace scantwin::monitor;

namespace {

std::string parse_error(const std::string& text, bool allow_remote = false) {
  return scantwin::test::what_of<std::invalid_argument>([&] { parse_http_endpoint(text, allow_remote); });
}

}  // namespace

TEST(LiveHttp, ParsesEndpoints) {
  auto ep = parse_http_endpoint("8080", false);
  EXPECT_EQ(ep.host, "127.0.0.1");
  EXPECT_EQ(ep.port, 8080);
  EXPECT_TRUE(ep.loopback);
  EXPECT_EQ(ep.url(), "http://127.0.0.1:8080/");
  ep = parse_http_endpoint("127.0.0.2:1", false);
  EXPECT_EQ(ep.host, "127.0.0.2");
  EXPECT_TRUE(ep.loopback);
  ep = parse_http_endpoint("[::1]:65535", false);
  EXPECT_EQ(ep.host, "::1");
  EXPECT_EQ(ep.port, 65535);
  EXPECT_EQ(ep.url(), "http://[::1]:65535/");
  ep = parse_http_endpoint("localhost:9000", false);
  EXPECT_EQ(ep.host, "127.0.0.1");
  ep = parse_http_endpoint("0.0.0.0:8080", true);
  EXPECT_FALSE(ep.loopback);
}

TEST(LiveHttp, BadEndpointsAreOneLineNamingTheValue) {
  EXPECT_EQ(parse_error("99999"), "--http 99999: port 99999 out of range 0..65535");
  EXPECT_EQ(parse_error("example.org:80"),
            "--http example.org:80: 'example.org' is not a numeric IP address or localhost (e.g. 127.0.0.1:8080; host "
            "names are not resolved)");
  EXPECT_EQ(parse_error("127.0.0.1:"),
            "--http 127.0.0.1:: the port '' is not a number 0..65535 (expected PORT, IPv4:PORT or [IPv6]:PORT)");
  EXPECT_EQ(parse_error("-1"), "--http -1: the port '-1' is not a number 0..65535 (expected PORT, IPv4:PORT or [IPv6]:PORT)");
  EXPECT_EQ(parse_error("[::1]8080"), "--http [::1]8080: expected [IPv6]:PORT");
  EXPECT_EQ(parse_error("192.168.1.10:8080"),
            "--http 192.168.1.10:8080: 192.168.1.10 is not a loopback address; the page shows this machine's "
            "controller state to anyone who reaches it: add --http-allow-remote to serve it there anyway");
  for (const auto& e : {parse_error("99999"), parse_error("x:y"), parse_error("0.0.0.0:1")})
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
}

TEST(LiveHttp, TakenPortIsABadFlag) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  ASSERT_EQ(::listen(fd, 1), 0);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  const int port = ntohs(a.sin_port);
  LiveView view;
  const HttpEndpoint ep = parse_http_endpoint(std::to_string(port), false);
  try {
    LiveHttpServer server(view, ep);
    ADD_FAILURE() << "bound a port that is taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "--http 127.0.0.1:" + std::to_string(port) + ": cannot listen: Address already in use");
  }
  ::close(fd);
}

TEST(LiveHttp, StateAndEventStreamFollowTheView) {
  LiveView view;
  LiveHttpServer server(view, parse_http_endpoint("127.0.0.1:0", false));
  ASSERT_GT(server.port(), 0);
  httplib::Client cli("127.0.0.1", server.port());
  auto r = cli.Get("/api/state");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 503);  // nothing published yet
  view.publish(R"({"scans":[1]})");
  r = cli.Get("/api/state");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->body, R"({"scans":[1]})");
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/json");
  EXPECT_NE(r->get_header_value("Content-Security-Policy").find("default-src 'none'"), std::string::npos);

  // The stream: the current state at once, then every new one, in order; ends with the final one.
  std::string received;
  std::mutex m;
  std::atomic<int> states{0};
  std::thread reader([&] {
    httplib::Client sse("127.0.0.1", server.port());
    sse.set_read_timeout(20, 0);
    sse.Get("/api/events", [&](const char* data, std::size_t n) {
      std::lock_guard<std::mutex> lk(m);
      received.append(data, n);
      std::size_t count = 0, at = 0;
      while ((at = received.find("event: state\n", at)) != std::string::npos) ++count, ++at;
      states.store(static_cast<int>(count));
      return received.find(R"(data: {"scans":[1,2,3],"final":true})") == std::string::npos;
    });
  });
  auto wait_states = [&](int n) {
    for (int i = 0; i < 500 && states.load() < n; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return states.load();
  };
  EXPECT_EQ(wait_states(1), 1);
  view.publish(R"({"scans":[1,2]})");
  EXPECT_EQ(wait_states(2), 2);
  view.publish(R"({"scans":[1,2,3],"final":true})", true);
  server.drain(std::chrono::seconds(5));  // returns once the stream has sent the final state
  EXPECT_EQ(wait_states(3), 3);
  reader.join();
  const std::string want = "retry: 2000\n\nid: 1\nevent: state\ndata: {\"scans\":[1]}\n\n"
                           "id: 2\nevent: state\ndata: {\"scans\":[1,2]}\n\n"
                           "id: 3\nevent: state\ndata: {\"scans\":[1,2,3],\"final\":true}\n\n";
  // Between the states: comment lines (": alive", the server's delivery confirmations), which an
  // EventSource ignores; the states themselves exactly, in order.
  EXPECT_EQ(std::regex_replace(received, std::regex(": alive\n\n"), ""), want);
  server.stop();
}

// A page whose stream broke shortly before the run ended comes back after the retry interval: the
// monitor waits for it, so it gets the final state (CI: a loaded machine's page stayed on
// "reconnecting" for good, the monitor having exited with no stream open).
TEST(LiveHttp, DrainWaitsForAPageThatIsReconnectingAndItGetsTheFinalState) {
  LiveView view;
  LiveHttpServer server(view, parse_http_endpoint("127.0.0.1:0", false));
  view.publish(R"({"scans":[1]})");
  {  // the first connection: one state, then the page's side drops it
    httplib::Client sse("127.0.0.1", server.port());
    sse.set_read_timeout(20, 0);
    sse.Get("/api/events", [&](const char*, std::size_t) { return false; });
  }
  std::atomic<bool> reconnected_got_final{false};
  std::thread page([&] {  // the EventSource's reconnect, 1.5 s later (retry: 2000 ms)
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    httplib::Client sse("127.0.0.1", server.port());
    sse.set_read_timeout(20, 0);
    std::string got;
    sse.Get("/api/events", [&](const char* data, std::size_t n) {
      got.append(data, n);
      if (got.find(R"("final":true)") == std::string::npos) return true;
      reconnected_got_final = true;
      return false;
    });
  });
  // The stream's end is seen by the server's thread: give it the time to note it.
  for (int i = 0; i < 100; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  view.publish(R"({"scans":[1,2],"final":true})", true);
  server.drain(std::chrono::seconds(30));
  EXPECT_TRUE(reconnected_got_final.load()) << "drain returned before the reconnecting page had the final state";
  page.join();
  server.stop();
}

// A page closed long before the end is not waited for: drain returns once it is older than the
// reconnect window (3.5 s), far before its 60 s bound.
TEST(LiveHttp, DrainDoesNotWaitForAPageClosedLongAgo) {
  LiveView view;
  LiveHttpServer server(view, parse_http_endpoint("127.0.0.1:0", false));
  view.publish(R"({"scans":[1]})");
  {
    httplib::Client sse("127.0.0.1", server.port());
    sse.set_read_timeout(20, 0);
    sse.Get("/api/events", [&](const char*, std::size_t) { return false; });
  }
  view.publish(R"({"scans":[1],"final":true})", true);
  const auto t0 = std::chrono::steady_clock::now();
  server.drain(std::chrono::seconds(60));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(30));
  server.stop();
}

TEST(LiveHttp, ReadOnlyAndLoopbackHostOnly) {
  LiveView view;
  view.publish("{}");
  LiveHttpServer server(view, parse_http_endpoint("0", false));
  httplib::Client cli("127.0.0.1", server.port());
  for (const char* path : {"/", "/live.js", "/api/state"}) {
    auto r = cli.Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 200) << path;
  }
  auto r = cli.Post("/api/state", "{}", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 405);
  EXPECT_EQ(r->get_header_value("Allow"), "GET, HEAD");
  r = cli.Put("/", "x", "text/plain");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 405);
  r = cli.Delete("/api/state");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 405);
  r = cli.Get("/etc/passwd");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 404);
  r = cli.Get("/api/state", {{"Host", "rebind.example:" + std::to_string(server.port())}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
  r = cli.Get("/api/state", {{"Host", "localhost:" + std::to_string(server.port())}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
}

TEST(LiveHttp, PageReferencesNothingOutsideTheMonitor) {
  // The only absolute URL is the SVG namespace (an identifier, never fetched).
  const std::regex url(R"((https?:)?//[A-Za-z0-9.\-]+)");
  for (const std::string* text : {&live_page_html(), &live_page_js()}) {
    for (auto it = std::sregex_iterator(text->begin(), text->end(), url); it != std::sregex_iterator(); ++it)
      EXPECT_EQ(it->str(), "http://www.w3.org") << "external reference in the live page";
  }
  EXPECT_NE(live_page_html().find(R"(<script src="/live.js">)"), std::string::npos);
  for (const char* name : {"\\u03b8z", "\\u03b8x", "\\u03b8y", "nrad", "nm"})
    EXPECT_NE(live_page_js().find(name), std::string::npos) << name;
}

// Connections over real sockets on 127.0.0.1: strangers (no valid token yet) get one answer,
// a short deadline and a small pool of their own, so the operator is always answered; a
// response gets its own write deadline.

#include <fstream>

#include <catch2/catch.hpp>

#include "support.hpp"

using namespace semvtr;
using namespace semvtr::test;
using namespace std::chrono_literals;

namespace {

int answers(const std::string& bytes) {
  int n = 0;
  for (auto at = bytes.find("HTTP/1.1 "); at != std::string::npos; at = bytes.find("HTTP/1.1 ", at + 1)) ++n;
  return n;
}

std::string status_request(const std::string& authorization = "") {
  return "GET /api/status HTTP/1.1\r\nHost: 127.0.0.1\r\n" +
         (authorization.empty() ? "" : "Authorization: " + authorization + "\r\n") + "\r\n";
}

}  // namespace

TEST_CASE("the operator is answered beside 100 idle strangers and a few half requests", "[server][limits][pools]") {
  TestServer s;
  std::vector<std::unique_ptr<RawConnection>> strangers;
  for (int i = 0; i < 100; ++i) strangers.push_back(std::make_unique<RawConnection>(s.port()));
  for (int i = 0; i < 5; ++i) {
    strangers.push_back(std::make_unique<RawConnection>(s.port()));
    strangers.back()->send("GET /api/status HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Half: ");
  }
  CHECK(http(s.port(), "GET", "/api/status", s.op()).status == 200);
  WsClient console(s.port(), {{"Authorization", s.op()}});
  CHECK(console.connected());
}

TEST_CASE("a connection without a token gets one answer and is closed", "[server][limits][pools]") {
  TestServer s;
  const auto start = std::chrono::steady_clock::now();
  const std::string answer = raw_exchange(s.port(), status_request() + status_request(), 5s);
  CHECK(std::chrono::steady_clock::now() - start < 3s);  // closed by the server, not the timeout
  CHECK(answers(answer) == 1);
  CHECK(answer.rfind("HTTP/1.1 401", 0) == 0);
  CHECK(answer.find("\r\nConnection: close\r\n") != std::string::npos);
}

TEST_CASE("a connection with a token is kept alive", "[server][limits][pools]") {
  TestServer s;
  const std::string answer = raw_exchange(s.port(), status_request(s.obs()) + status_request(s.obs()), 1s);
  CHECK(answers(answer) == 2);
  CHECK(answer.find("Connection: close") == std::string::npos);
}

TEST_CASE("a stranger that sends nothing is closed at the first-request timeout", "[server][limits][pools]") {
  TestServer s(nullptr, [](server::ServerConfig& c) { c.first_request_timeout = 300ms; });
  RawConnection idle(s.port());
  const auto start = std::chrono::steady_clock::now();
  REQUIRE(idle.closed_by_server(5s));
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  CHECK(elapsed == Approx(0.3).margin(0.25));
}

TEST_CASE("a new stranger beyond their pool closes the oldest stranger", "[server][limits][pools]") {
  TestServer s(nullptr, [](server::ServerConfig& c) { c.max_unauthenticated_connections = 2; });
  RawConnection oldest(s.port()), middle(s.port());
  CHECK_FALSE(oldest.closed_by_server(200ms));
  RawConnection newest(s.port());
  CHECK(oldest.closed_by_server(2s));
  CHECK_FALSE(middle.closed_by_server(200ms));
  CHECK_FALSE(newest.closed_by_server(200ms));
}

TEST_CASE("a token-bearing connection leaves the strangers' pool", "[server][limits][pools]") {
  TestServer s(nullptr, [](server::ServerConfig& c) { c.max_unauthenticated_connections = 1; });
  RawConnection console(s.port());
  console.send(status_request(s.obs()));
  CHECK_FALSE(console.closed_by_server(300ms));  // answered and kept, no longer a stranger
  RawConnection a(s.port()), b(s.port());
  CHECK(a.closed_by_server(2s));  // b took the one stranger's place
  CHECK_FALSE(console.closed_by_server(300ms));
}

TEST_CASE("a slow reader still gets a large answer whole", "[server][limits][write]") {
  // Past the request's 300 ms: the write has its own deadline (the stall timeout, 10 s).
  TestServer s(nullptr, [](server::ServerConfig& c) { c.request_timeout = 300ms; });
  const std::string body(16 << 20, 'x');
  std::ofstream(s.dir.path / "web" / "big.txt") << body;
  RawConnection reader(s.port(), 64 * 1024);
  reader.send("GET /big.txt HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
  // 64 KiB every 4 ms: about 1 s for the whole body, over three times the read deadline.
  const std::string answer = reader.read_slowly(64 * 1024, 4ms, 20s);
  REQUIRE(answer.rfind("HTTP/1.1 200", 0) == 0);
  CHECK(answer.size() - (answer.find("\r\n\r\n") + 4) == body.size());
}

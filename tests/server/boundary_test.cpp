// Every boundary catches and answers: an exception while answering a request, handling a stream
// message or running an io handler ends that piece of work, never the server.

#include <iostream>
#include <sstream>
#include <stdexcept>

#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <catch2/catch.hpp>

#include "detail/io_loop.hpp"
#include "support.hpp"

using namespace semvtr;
using namespace semvtr::test;
using namespace std::chrono_literals;

namespace {

struct NotAStdException {};

// A driver that fails: take-off throws what is no std::exception, emergency a runtime_error.
class FaultyVehicle : public FakeVehicle {
 public:
  void takeoff() override { throw NotAStdException{}; }
  void emergency() override { throw std::runtime_error("radio link lost"); }
};

// Collects what is written to std::cerr while alive.
struct CerrCapture {
  CerrCapture() : old(std::cerr.rdbuf(text.rdbuf())) {}
  ~CerrCapture() { std::cerr.rdbuf(old); }
  std::ostringstream text;
  std::streambuf* old;
};

}  // namespace

TEST_CASE("a request whose handler throws is a 500 and the server goes on", "[server][boundary]") {
  TestServer s(std::make_shared<FaultyVehicle>());
  const auto r = http(s.port(), "POST", "/api/drone/takeoff", s.op());
  CHECK(r.status == 500);
  CHECK(r.json()["error"]["code"] == "internal");
  CHECK(r.json()["error"]["message"].get<std::string>().find("not a std::exception") != std::string::npos);
  CHECK(http(s.port(), "GET", "/api/status", s.obs()).status == 200);
}

TEST_CASE("a stream message whose handler throws is that client's error and its session goes on",
          "[server][boundary]") {
  TestServer s(std::make_shared<FaultyVehicle>());
  WsClient c(s.port(), {{"Authorization", s.op()}});
  REQUIRE(c.connected());
  c.send(R"({"type": "emergency"})");
  const auto e = c.read_type("error", 2s);
  REQUIRE(e);
  CHECK((*e)["code"] == "internal");
  CHECK((*e)["message"].get<std::string>().find("radio link lost") != std::string::npos);
  c.send(R"({"type": "ping", "id": 1})");
  CHECK(c.read_type("pong", 2s));
}

TEST_CASE("an exception out of an io handler is logged and the io loop runs on", "[server][boundary]") {
  boost::asio::io_context ioc;
  bool after = false;
  boost::asio::post(ioc, [] { throw std::runtime_error("a handler's bug"); });
  boost::asio::post(ioc, [&] { after = true; });
  CerrCapture cerr;
  semvtr::server::detail::run_io(ioc);
  CHECK(after);
  CHECK(cerr.text.str().find("a handler's bug") != std::string::npos);
}

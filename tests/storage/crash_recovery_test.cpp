// kill -9 of a real `semvtr serve --drone sim` mid-teach, then a restart: the route comes back
// finished, with the keyframes that reached the disk, and the teach's flight reads as
// interrupted, replaying exactly up to the kill (plain POSIX sockets, no Beast).

#include <catch2/catch.hpp>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "semvtr/storage/flight_replay.hpp"
#include "semvtr/storage/route_store.hpp"
#include "store_fixtures.hpp"

using namespace semvtr;
using namespace std::chrono_literals;
using nlohmann::json;
using semvtr::test::grid_keyframe;
using semvtr::test::read_bytes;
using semvtr::test::TempDir;
using semvtr::test::write_bytes;
namespace fs = std::filesystem;

namespace {

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

template <class F> bool eventually(F&& f, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (f()) return true;
    std::this_thread::sleep_for(50ms);
  }
  return f();
}

// Starts `semvtr serve --drone sim` on 127.0.0.1, any free port, stdout and stderr in files.
pid_t spawn_serve(const fs::path& data, const fs::path& out_file, const fs::path& err_file) {
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  const int out = ::open(out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int err = ::open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (out < 0 || err < 0 || ::dup2(out, 1) < 0 || ::dup2(err, 2) < 0) ::_exit(126);
  ::execl(SEMVTR_BINARY, "semvtr", "serve", "--drone", "sim", "--data", data.c_str(), "--bind", "127.0.0.1", "--port",
          "0", static_cast<char*>(nullptr));
  ::_exit(127);
}

// A running `semvtr serve`, once it listens; killed (SIGKILL) when destroyed if still running.
class ServeProcess {
 public:
  ServeProcess(const fs::path& data, const fs::path& logs)
      : out_(logs.string() + ".out"), err_(logs.string() + ".err") {
    pid_ = spawn_serve(data, out_, err_);
    REQUIRE(pid_ > 0);
    REQUIRE(eventually([&] { return parse_operator_url(); }, 20s));
  }
  ~ServeProcess() { kill(SIGKILL); }
  ServeProcess(const ServeProcess&) = delete;
  ServeProcess& operator=(const ServeProcess&) = delete;

  void kill(int signal) {
    if (pid_ <= 0) return;
    ::kill(pid_, signal);
    ::waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }
  pid_t pid() const { return pid_; }
  std::uint16_t port() const { return port_; }
  std::string bearer() const { return "Bearer " + token_; }
  std::string stderr_text() const { return read_text(err_); }

 private:
  // "  operator: http://127.0.0.1:PORT/?token=TOKEN" once the server listens.
  bool parse_operator_url() {
    const std::string text = read_text(out_);
    const std::string marker = "operator: http://127.0.0.1:";
    const auto at = text.find(marker);
    const auto end = text.find('\n', at);
    if (at == std::string::npos || end == std::string::npos) return false;
    const std::string url = text.substr(at + marker.size(), end - at - marker.size());
    port_ = static_cast<std::uint16_t>(std::stoi(url));
    token_ = url.substr(url.find("token=") + 6);
    return true;
  }

  fs::path out_, err_;
  pid_t pid_ = -1;
  std::uint16_t port_ = 0;
  std::string token_;
};

struct HttpAnswer {
  int status = 0;
  json body;
};

// One HTTP/1.1 request on a fresh connection, read until the server closes it.
HttpAnswer http(std::uint16_t port, const std::string& method, const std::string& target, const std::string& bearer,
                const std::string& body = "") {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  REQUIRE(fd >= 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(port);
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  timeval timeout{5, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  REQUIRE(::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) == 0);
  std::ostringstream request;
  request << method << " " << target << " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n"
          << "Authorization: " << bearer << "\r\nContent-Type: application/json\r\nContent-Length: " << body.size()
          << "\r\n\r\n"
          << body;
  const std::string bytes = request.str();
  REQUIRE(::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL) == static_cast<ssize_t>(bytes.size()));
  std::string answer;
  char buffer[4096];
  for (ssize_t n; (n = ::recv(fd, buffer, sizeof buffer, 0)) > 0;) answer.append(buffer, static_cast<std::size_t>(n));
  ::close(fd);
  HttpAnswer out;
  if (answer.rfind("HTTP/1.1 ", 0) == 0) out.status = std::stoi(answer.substr(9, 3));
  const auto head_end = answer.find("\r\n\r\n");
  if (head_end != std::string::npos) out.body = json::parse(answer.substr(head_end + 4), nullptr, false);
  return out;
}

std::size_t keyframes_on_disk(const fs::path& data, const std::string& id) {
  return RouteStore(data).load(id).route.keyframes.size();
}

}  // namespace

TEST_CASE("a teach killed with SIGKILL comes back finished after a restart, with what reached the disk",
          "[storage][crash]") {
  TempDir dir;
  const fs::path data = dir.path() / "data";
  std::string id;
  std::size_t on_disk = 0;
  {
    ServeProcess first(data, dir.path() / "first");
    const HttpAnswer taught =
        http(first.port(), "POST", "/api/teach", first.bearer(), R"({"name": "Crash loop", "pilot": "autopilot"})");
    REQUIRE(taught.status == 201);
    id = taught.body["route"]["id"];
    REQUIRE(eventually([&] { return RouteStore(data).exists(id) && keyframes_on_disk(data, id) >= 5; }, 20s));
    first.kill(SIGKILL);
    on_disk = keyframes_on_disk(data, id);
  }
  REQUIRE_FALSE(RouteStore(data).manifest(id).complete);

  ServeProcess second(data, dir.path() / "second");
  const HttpAnswer listed = http(second.port(), "GET", "/api/routes", second.bearer());
  REQUIRE(listed.status == 200);
  REQUIRE(listed.body["routes"].size() == 1);
  const json& route = listed.body["routes"][0];
  CHECK(route["id"] == id);
  const auto count = route["keyframe_count"].get<std::int64_t>();
  CHECK(std::abs(count - static_cast<std::int64_t>(on_disk)) <= 1);
  CHECK_THAT(route["metadata"]["recovered"]["reason"].get<std::string>(),
             Catch::Contains(std::to_string(count) + " keyframes recovered from keyframes.bin"));
  CHECK(RouteStore(data).manifest(id).complete);
  CHECK_THAT(second.stderr_text(),
             Catch::Contains("semvtr serve: recovered route " + id + ": the teach was interrupted"));
  // The teach's flight ends where the kill cut it: no end record, at most the last record torn,
  // and every tick before replays exactly.
  const json flights = http(second.port(), "GET", "/api/flights", second.bearer()).body["flights"];
  REQUIRE(flights.size() == 1);
  CHECK(flights[0]["outcome"] == "interrupted");
  CHECK(flights[0]["route_id"] == id);
  const ReplayResult replay = replay_flight(data / "flights" / (flights[0]["id"].get<std::string>() + ".flight"));
  CHECK(replay.identical());
  CHECK(replay.ticks == flights[0]["ticks"].get<std::int64_t>());
  CHECK(replay.ticks > 0);
  CHECK(replay.problems.size() <= 1);
  second.kill(SIGKILL);  // the restarted server never flew: nothing to land
}

TEST_CASE("a second semvtr serve on the same data directory exits naming the first one's pid", "[storage][crash]") {
  TempDir dir;
  const fs::path data = dir.path() / "data";
  ServeProcess first(data, dir.path() / "first");
  const pid_t second = spawn_serve(data, dir.path() / "second.out", dir.path() / "second.err");
  REQUIRE(second > 0);
  int status = 0;
  const bool exited = eventually([&] { return ::waitpid(second, &status, WNOHANG) == second; }, 20s);
  if (!exited) {  // it serves too: stop it, the test has failed
    ::kill(second, SIGKILL);
    ::waitpid(second, nullptr, 0);
  }
  REQUIRE(exited);
  CHECK(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) != 0);
  CHECK_THAT(read_text(dir.path() / "second.err"),
             Catch::Contains(data.string() + " is in use by another semvtr process (pid " +
                             std::to_string(first.pid()) + "); stop it or use --data OTHER"));
  CHECK(http(first.port(), "GET", "/api/routes", first.bearer()).status == 200);
}

TEST_CASE("the server lists a damaged stretch of a route and logs it at start", "[storage][crash]") {
  TempDir dir;
  const fs::path data = dir.path() / "data";
  Route route;
  route.keyframes = {grid_keyframe(0, 2), grid_keyframe(1, 2), grid_keyframe(2, 2)};  // 71 bytes each
  RouteStore(data).save("flipped", route, json::object());
  const fs::path file = data / "routes/flipped/keyframes.bin";
  std::vector<std::uint8_t> bytes = read_bytes(file);
  bytes[16 + 71 + 8 + 2] ^= 0x10;  // record 1's timestamp
  write_bytes(file, bytes);

  ServeProcess server(data, dir.path() / "server");
  const HttpAnswer loaded = http(server.port(), "GET", "/api/routes/flipped", server.bearer());
  REQUIRE(loaded.status == 200);
  CHECK(loaded.body["keyframes"].size() == 2);
  const std::string message = file.string() +
                              ": record 1 at byte 87 fails its CRC check; 71 bytes skipped "
                              "(1 record lost), resynchronised at byte 158";
  CHECK(loaded.body["damaged"] ==
        json::array({{{"offset", 87}, {"size", 71}, {"first_record", 1}, {"records_lost", 1}, {"message", message}}}));
  CHECK_THAT(server.stderr_text(), Catch::Contains("semvtr serve: damaged: " + message));
}

#include "support.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <random>
#include <stdexcept>

#include <opencv2/core.hpp>

namespace semvtr::test {

using Clock = std::chrono::steady_clock;

FakeVehicle::FakeVehicle(double rate_hz, bool with_image, bool with_detections)
    : rate_hz_(rate_hz), with_image_(with_image), with_detections_(with_detections), next_(Clock::now()) {}

void FakeVehicle::takeoff() {
  std::lock_guard lock(mutex_);
  if (state_ == FlyingState::landed) state_ = FlyingState::hovering;
}
void FakeVehicle::land() {
  std::lock_guard lock(mutex_);
  if (state_ != FlyingState::emergency) state_ = FlyingState::landed;
}
void FakeVehicle::emergency() {
  ++emergencies_;
  std::lock_guard lock(mutex_);
  state_ = FlyingState::emergency;
}
void FakeVehicle::command(const VelocityCommand& command) {
  std::lock_guard lock(mutex_);
  last_ = command;
  ++commands_;
}
VelocityCommand FakeVehicle::last_command() const {
  std::lock_guard lock(mutex_);
  return last_;
}
std::uint64_t FakeVehicle::commands() const {
  std::lock_guard lock(mutex_);
  return commands_;
}
void FakeVehicle::set_flying_state(FlyingState state) {
  std::lock_guard lock(mutex_);
  state_ = state;
}

void FakeVehicle::set_alerts(std::vector<std::string> alerts) {
  std::lock_guard lock(mutex_);
  alerts_ = std::move(alerts);
}

Telemetry FakeVehicle::telemetry() const {
  std::lock_guard lock(mutex_);
  Telemetry t;
  t.flying_state = state_;
  t.alerts = alerts_;
  t.altitude_m = state_ == FlyingState::hovering ? 1.0 : 0.0;
  return t;
}

std::optional<Frame> FakeVehicle::next_frame(std::chrono::milliseconds timeout) {
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate_hz_));
  Clock::time_point at;
  {
    std::lock_guard lock(mutex_);
    next_ = std::max(next_ + period, Clock::now() - period);
    at = next_;
  }
  if (at - Clock::now() > timeout) {
    std::this_thread::sleep_for(timeout);
    return std::nullopt;
  }
  std::this_thread::sleep_until(at);
  Frame f;
  {
    std::lock_guard lock(mutex_);
    t_ += 1.0 / rate_hz_;
    f.timestamp_s = t_;
  }
  f.telemetry = telemetry();
  if (with_detections_)
    f.detections =
        std::vector<Detection>{{56, "chair", {40, 100, 90, 200}, 0.9f}, {62, "tv", {200, 60, 280, 120}, 0.8f}};
  f.T_world_body = Pose{f.timestamp_s * 0.1, 0, 1, 0};
  if (with_image_) f.image = cv::Mat(240, 320, CV_8UC3, cv::Scalar(90, 120, 150));
  return f;
}

TempDir::TempDir() {
  std::random_device random;
  path = std::filesystem::temp_directory_path() / ("semvtr-server-test-" + std::to_string(random()));
  std::filesystem::create_directories(path);
}
TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path, ec);
}

server::ServerConfig test_config(const std::filesystem::path& data_dir) {
  server::ServerConfig c;
  c.port = 0;
  c.data_dir = data_dir / "data";
  c.web_dir = data_dir / "web";
  c.landing_timeout = std::chrono::milliseconds(3000);
  return c;
}

TestServer::TestServer(std::shared_ptr<Vehicle> v, Tweak tweak, server::FrameDetector detector)
    : vehicle(v ? std::move(v) : std::make_shared<FakeVehicle>()) {
  server::ServerConfig config = test_config(dir.path);
  if (tweak) tweak(config);
  std::filesystem::create_directories(config.web_dir);
  server = std::make_unique<server::Server>(config, vehicle, std::move(detector));
  server->start();
}

TestServer::~TestServer() { server->stop(); }

RawConnection::RawConnection(std::uint16_t port, int receive_buffer_bytes) {
  fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error("socket failed");
  if (receive_buffer_bytes > 0)
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &receive_buffer_bytes, sizeof receive_buffer_bytes);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(port);
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    ::close(fd_);
    throw std::runtime_error("connect to 127.0.0.1 failed");
  }
}

RawConnection::~RawConnection() { ::close(fd_); }

void RawConnection::send(const std::string& bytes) {
  if (::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(bytes.size()))
    throw std::runtime_error("send failed");
}

bool RawConnection::closed_by_server(std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  char chunk[4096];
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) return false;
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) return false;
    if (::recv(fd_, chunk, sizeof chunk, 0) <= 0) return true;
  }
}

std::string RawConnection::read_slowly(std::size_t chunk, std::chrono::milliseconds pause,
                                       std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  std::string out, buffer(chunk, '\0');
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) return out;
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) return out;
    const ssize_t n = ::recv(fd_, buffer.data(), chunk, 0);
    if (n <= 0) return out;
    out.append(buffer, 0, static_cast<std::size_t>(n));
    std::this_thread::sleep_for(pause);
  }
}

nlohmann::json HttpResult::json() const { return nlohmann::json::parse(body, nullptr, false); }

nlohmann::json server_status(std::uint16_t port, const std::string& authorization) {
  return http(port, "GET", "/api/status", authorization).json();
}

double percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const auto i = static_cast<std::size_t>(std::clamp(p, 0.0, 1.0) * (values.size() - 1));
  return values[i];
}

}  // namespace semvtr::test

#include "api_fixture.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "fuzz_support.hpp"
#include "semvtr/drone/simulator_control.hpp"

namespace semvtr::fuzz {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using server::detail::HttpResponse;

// Answers like a simulated drone on the ground (or in the air), and does nothing: the pipeline
// never runs. A simulator, so that the world map and the simulator's orders are reached too.
class IdleVehicle : public Vehicle, public SimulatorControl {
 public:
  explicit IdleVehicle(FlyingState state) { telemetry_.flying_state = state; }
  void takeoff() override {}
  void land() override {}
  void emergency() override {}
  void command(const VelocityCommand&) override {}
  std::optional<Frame> next_frame(std::chrono::milliseconds) override { return std::nullopt; }
  Telemetry telemetry() const override { return telemetry_; }
  CameraSize camera() const override { return {320, 240}; }
  std::string describe() const override { return "fuzz vehicle"; }
  SimulatorControl* simulator() override { return this; }
  const World& world() const override { return world_; }
  void start_autopilot() override {}
  bool autopilot_active() const override { return false; }
  void stop_autopilot() override {}
  void reset_to_start() override {}

 private:
  Telemetry telemetry_;
  const World world_ = default_world();
};

void write_file(const fs::path& path, std::string_view text) { std::ofstream(path, std::ios::binary) << text; }

// What every fixture shares, made once: data/server/tokens.json with the fixed tokens, web/ with
// an index page, and the secret beside web/. Removed at exit; in RAM when /dev/shm exists.
struct Scratch {
  Scratch() {
    const fs::path base = fs::is_directory("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
    root = base / ("semvtr-fuzz-" + std::to_string(::getpid()));
    fs::create_directories(root / "data" / "server");
    fs::create_directories(root / "web" / "js");
    write_file(root / "data" / "server" / "tokens.json",
               json{{"operator", kOperatorToken}, {"observer", kObserverToken}}.dump());
    write_file(root / "web" / "index.html", "<!doctype html><title>semvtr</title>");
    write_file(root / "web" / "js" / "app.js", "export {};");
    write_file(root / "secret.txt", kSecret);
    tokens = server::detail::Tokens::load_or_create(root / "data");
  }
  ~Scratch() {
    std::error_code ignored;
    fs::remove_all(root, ignored);
  }
  fs::path root;
  server::detail::Tokens tokens;
};

Scratch& scratch() {
  static Scratch s;
  return s;
}

Keyframe keyframe(double t) {
  Keyframe k;
  k.timestamp_s = t;
  k.T_world_body = Pose{t, 1, 1.5, 0.5};
  k.scene.objects.push_back({56, "chair", {10, 20, 60, 120}, 0.9f});
  return k;
}

// One finished route of two keyframes with thumbnails, in a store of its own.
std::unique_ptr<RouteStore> fresh_store(const fs::path& data) {
  fs::remove_all(data / "routes");
  auto store = std::make_unique<RouteStore>(data);
  auto writer = store->create(std::string(kRouteId), "Lab loop", {320, 240}, json::object());
  for (double t : {0.0, 1.0}) writer->append(keyframe(t), {0xFF, 0xD8, 0xFF, 0xD9});
  writer->finish({{"world", "sfu-arena"}});
  return store;
}

bool has_line_break(std::string_view s) { return s.find_first_of("\r\n") != s.npos; }

bool is_error_body(const json& body) {
  const auto error = body.find("error");
  return error != body.end() && error->is_object() && error->value("code", json()).is_string() &&
         error->value("message", json()).is_string();
}

}  // namespace

ApiFixture::ApiFixture(FlyingState vehicle_state)
    : store_(fresh_store(scratch().root / "data")),
      pipeline_(std::make_unique<server::Pipeline>(std::make_shared<IdleVehicle>(vehicle_state), *store_, hub_,
                                                   server::PipelineConfig{})),
      api_(std::make_unique<server::detail::Api>(*pipeline_, *store_, scratch().tokens, scratch().root / "web",
                                                 "fuzz")) {}

ApiFixture::~ApiFixture() = default;

void check_response(const HttpResponse& r, std::string_view request) {
  FUZZ_CHECK(r.status >= 100 && r.status <= 599);
  for (const auto& [name, value] : r.headers) {
    FUZZ_CHECK(!name.empty() && !has_line_break(name) && !has_line_break(value));
    if (name == "Location") FUZZ_CHECK(value.starts_with('/') && !value.starts_with("//"));
  }
  // An error may quote the request's target: the secret's text there is the client's, not a leak.
  FUZZ_CHECK(r.body.find(kSecret) == std::string::npos || request.find(kSecret) != std::string_view::npos);
  if (r.content_type != "application/json") return;
  const json body = json::parse(r.body, nullptr, false);
  FUZZ_CHECK(!body.is_discarded());
  if (r.status >= 400) FUZZ_CHECK(is_error_body(body));
}

void check_stream_message(std::string_view text) {
  const json m = json::parse(text, nullptr, false);
  FUZZ_CHECK(m.is_object() && m.value("type", json()).is_string());
}

}  // namespace semvtr::fuzz

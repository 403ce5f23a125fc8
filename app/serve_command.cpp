// semvtr serve: the operator server (docs/api.md) in front of the simulator or a Bebop 2.

#include <pthread.h>
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "options.hpp"
#include "semvtr/core/config.hpp"
#include "semvtr/detector/async_detector.hpp"
#include "semvtr/detector/mission_filter.hpp"
#include "semvtr/drone/bebop/bebop_link.hpp"
#include "semvtr/drone/simulated_drone.hpp"
#include "semvtr/server/server.hpp"

namespace semvtr::app {
namespace {

namespace fs = std::filesystem;

constexpr const char* kServeHelp =
    "usage: semvtr serve [--drone sim|bebop] [--world FILE|NAME] [--data DIR] [--bind ADDR]\n"
    "                    [--port N] [--web DIR] [--profile default|paper] [--bebop-address IP]\n"
    "                    [--config FILE] [--bebop-config FILE] [--flights-budget-mb MB]\n"
    "                    [--flight-image-hz HZ] [--flight-heatmap-every N] [detector options]\n"
    "Runs the operator server: the browser console, the REST API for scripted missions and the\n"
    "live streams (docs/api.md). Prints the URL to open (with the operator token). SIGINT or\n"
    "SIGTERM stops the mission, hovers, lands and exits.\n\n"
    "  --drone sim|bebop   the simulator (default) or a Parrot Bebop 2 over Wi-Fi\n"
    "  --world FILE|NAME   simulator world: a file, or a built-in NAME / builtin:NAME\n"
    "                      (default: the built-in sfu-arena)\n"
    "  --data DIR          routes and tokens (default ./semvtr-data)\n"
    "  --bind ADDR         listen address (default 127.0.0.1; 0.0.0.0 exposes it to the network)\n"
    "  --port N            TCP port (default 8080; 0 picks a free one)\n"
    "  --web DIR           the console's files (default: web/ in the first data place holding\n"
    "                      it: $SEMVTR_DATA_DIR, next to the executable, ../share/semvtr, ...)\n"
    "  --profile NAME      configuration profile for teach and repeat (default \"default\")\n"
    "  --config FILE       configuration JSON applied on top of the profile; with --drone bebop\n"
    "                      its \"bebop\" section sets the link (address, limits, camera tilt,\n"
    "                      link timeouts: keys in docs/bebop.md)\n"
    "  --bebop-address IP  the Bebop's address (default 192.168.42.1)\n"
    "  --bebop-config FILE the link's settings as JSON (keys in docs/bebop.md, e.g. ports);\n"
    "                      --bebop-address wins over its \"address\"\n"
    "  --flights-budget-mb MB  every teach and repeat is recorded to DATA/flights/ (semvtr\n"
    "                      replay, GET /api/flights); the oldest go when they pass MB\n"
    "                      (default 1024; 0 records none)\n"
    "  --flight-image-hz HZ    camera JPEGs per second in a flight (default 1; 0: none)\n"
    "  --flight-heatmap-every N  a repeat's heatmap in its flight after every N ticks, for the\n"
    "                      console's scrubber (default 2; 0: none)\n\n"
    "detector options: the Bebop's video always goes to the detector (SSD by default); the\n"
    "simulator detects with its world's model unless --model is given, then its rendered\n"
    "camera goes to that network instead:\n";

struct ServeArgs {
  std::string drone = "sim";
  std::string world_file, profile = "default", config_file;
  bool bebop_config_given = false;
  std::optional<std::string> bebop_address;
  bebop::BebopConfig bebop;
  server::ServerConfig server;
  DetectorConfig detector;
  bool model_given = false;     // --model: the simulator's camera goes to the network too
  std::string detector_option;  // the first detector option given, for the error below
};

void set_flights_budget(server::PipelineConfig& pipeline, double mb) {
  if (!(mb >= 0 && mb <= 1e7)) throw std::invalid_argument("--flights-budget-mb: expected 0..10000000");
  pipeline.record_flights = mb > 0;
  pipeline.flights.budget_bytes = static_cast<std::uint64_t>(mb * 1024 * 1024);
}

// Runs `read` on the file's JSON; any error names the file.
template <class Read> auto read_json_file(const std::string& flag, const std::string& file, Read read) {
  std::ifstream in(file);
  if (!in) throw std::invalid_argument(flag + ": cannot open '" + file + "'");
  try {
    return read(nlohmann::json::parse(in));
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(file + ": not valid JSON: " + e.what());
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(file + ": " + e.what());
  }
}

bebop::BebopConfig bebop_config_file(const std::string& file) {
  return read_json_file("--bebop-config", file,
                        [](const nlohmann::json& j) { return bebop::bebop_config_from_json(j); });
}

// --config: the mission's sections on top of the profile, and the link's "bebop" section, each
// with its strict reader (an unknown key or a wrong type names the key). Returns the mission's part.
nlohmann::json apply_config_file(ServeArgs& out) {
  return read_json_file("--config", out.config_file, [&](nlohmann::json j) {
    if (j.is_object() && j.contains("bebop")) {
      if (out.drone != "bebop") throw std::invalid_argument("the \"bebop\" section is for --drone bebop");
      if (out.bebop_config_given)
        throw std::invalid_argument("the \"bebop\" section and --bebop-config both set the link: give one");
      out.bebop = bebop::bebop_config_from_json(j["bebop"]);
      j.erase("bebop");
    }
    out.server.pipeline.mission = apply_config_patch(out.server.pipeline.mission, j);
    return j;
  });
}

ServeArgs parse_serve_args(const Args& args) {
  ServeArgs out;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (parse_detector_option(args, i, out.detector)) {
      out.model_given = out.model_given || a == "--model";
      if (out.detector_option.empty()) out.detector_option = a;
      continue;
    }
    if (a == "--drone")
      out.drone = option_value(args, i);
    else if (a == "--world")
      out.world_file = option_value(args, i);
    else if (a == "--data")
      out.server.data_dir = option_value(args, i);
    else if (a == "--bind")
      out.server.bind_address = option_value(args, i);
    else if (a == "--web")
      out.server.web_dir = option_value(args, i);
    else if (a == "--profile")
      out.profile = option_value(args, i);
    else if (a == "--bebop-address")
      out.bebop_address = option_value(args, i);
    else if (a == "--bebop-config") {
      out.bebop = bebop_config_file(option_value(args, i));
      out.bebop_config_given = true;
    } else if (a == "--config")
      out.config_file = option_value(args, i);
    else if (a == "--flights-budget-mb")
      set_flights_budget(out.server.pipeline, number_value(args, i));
    else if (a == "--flight-image-hz") {
      const double hz = number_value(args, i);
      if (!(hz >= 0 && hz <= 30)) throw std::invalid_argument("--flight-image-hz: expected 0..30");
      out.server.pipeline.flights.image_hz = hz;
    } else if (a == "--flight-heatmap-every") {
      const int every = int_value(args, i);
      if (every < 0 || every > 10000) throw std::invalid_argument("--flight-heatmap-every: expected 0..10000");
      out.server.pipeline.flights.heatmap_every_ticks = every;
    } else if (a == "--port") {
      const int port = int_value(args, i);
      if (port < 0 || port > 65535) throw std::invalid_argument("--port: expected 0..65535");
      out.server.port = static_cast<std::uint16_t>(port);
    } else {
      throw std::invalid_argument("unknown argument '" + a + "' (see --help)");
    }
  }
  if (out.drone != "sim" && out.drone != "bebop") throw std::invalid_argument("--drone: expected sim or bebop");
  if (out.drone == "bebop" && !out.world_file.empty()) throw std::invalid_argument("--world is for --drone sim");
  if (out.drone == "sim" && !out.detector_option.empty() && !out.model_given)
    throw std::invalid_argument(out.detector_option + " is for a real detector: with --drone sim give --model too");
  out.server.pipeline.mission = Config::named(out.profile);
  const nlohmann::json mission_file = out.config_file.empty() ? nlohmann::json() : apply_config_file(out);
  if (out.bebop_address) out.bebop.address = *out.bebop_address;  // the flag wins over a file
  // The files are found before anything connects, and every error names where it looked.
  if (out.drone == "bebop" || out.model_given) {
    out.detector = checked_detector_config(out.detector);
    out.server.pipeline.mission = with_landmark_floor(out.server.pipeline.mission, out.detector, mission_file);
  }
  if (out.server.web_dir.empty())
    out.server.web_dir = server::default_web_dir();
  else if (!fs::exists(out.server.web_dir / "index.html"))  // used as given: the API still serves
    std::cerr << "semvtr serve: --web '" << out.server.web_dir.string()
              << "' has no index.html: the console will not load\n";
  return out;
}

// Blocks SIGINT/SIGTERM in every thread (threads inherit the mask) so that only sigwait sees them.
sigset_t block_stop_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  return set;
}

}  // namespace

int run_serve(const Args& args) {
  if (!args.empty() && (args[0] == "--help" || args[0] == "-h")) {
    std::cout << kServeHelp << kDetectorOptionsHelp;
    return 0;
  }
  ServeArgs parsed = parse_serve_args(args);
  const sigset_t signals = block_stop_signals();

  std::shared_ptr<Vehicle> vehicle;
  server::FrameDetector detect;
  std::shared_ptr<AsyncDetector> detector;
  if (parsed.drone == "sim") {
    const World world = parsed.world_file.empty() ? default_world() : world_named(parsed.world_file);
    SimulatedDroneOptions options;
    options.model_detections = !parsed.model_given;  // else the network reads the pictures
    auto drone = std::make_shared<SimulatedDrone>(world, options);
    drone->start();
    vehicle = drone;
  } else {
    auto link = std::make_shared<bebop::BebopLink>(parsed.bebop);
    std::cout << "connecting to the Bebop 2 at " << parsed.bebop.address << " ...\n";
    link->connect();
    vehicle = link;
  }
  if (parsed.drone == "bebop" || parsed.model_given) {
    auto network = make_detector(parsed.detector);
    std::cout << "detector: " << network->describe() << std::endl;
    detector = std::make_shared<AsyncDetector>(std::move(network));
    detector->start();
    detect = server::latest_result_detector(detector);
  }

  server::Server server(parsed.server, vehicle, std::move(detect));
  server.start();
  std::cout << "semvtr serve: " << vehicle->describe() << "\n"
            << "  operator: " << server.operator_url() << "\n"
            << "  observer: " << server.observer_url() << "\n"
            << "  (tokens in " << (parsed.server.data_dir / "server" / "tokens.json").string()
            << "; Ctrl-C lands and exits)" << std::endl;
  int signal = 0;
  sigwait(&signals, &signal);
  std::cout << "semvtr serve: " << (signal == SIGINT ? "SIGINT" : "SIGTERM")
            << ": stopping the mission, hovering, landing" << std::endl;
  server.stop();
  if (detector) detector->stop();
  std::cout << "semvtr serve: stopped" << std::endl;
  return 0;
}

}  // namespace semvtr::app

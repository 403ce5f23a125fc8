// semvtr world: generated worlds (world_generator.hpp) and the camera picture at a pose.

#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "commands.hpp"
#include "options.hpp"
#include "semvtr/core/angles.hpp"
#include "semvtr/drone/simulator.hpp"
#include "semvtr/drone/world_generator.hpp"

namespace semvtr::app {
namespace {

constexpr const char* kUsage =
    "usage: semvtr world generate --kind KIND --seed N [--out FILE]\n"
    "       semvtr world kinds\n"
    "       semvtr world render --world FILE|NAME --at X,Y,Z,YAW_DEG --out F.png [--seed N]\n"
    "generate: writes a semvtr-world/1 world of KIND drawn from seed N to FILE (default: stdout).\n"
    "  The same kind and seed give the same world. Every generated world keeps its route clear\n"
    "  of walls and objects, shows the detector objects all along it (no blind stretch) and\n"
    "  starts its repeats in a disc inside the arena.\n"
    "kinds: lists the kinds, a line each.\n"
    "render: writes the simulated camera's picture (what `semvtr detect F.png` reads) with the\n"
    "  camera at X,Y,Z (metres) facing YAW_DEG (counter-clockwise from east). NAME is a built-in\n"
    "  world; --seed chooses the sensor noise of worlds with render.lighting.noise_sigma (default 1).\n";

int kinds() {
  for (const auto& k : world_kinds()) {
    std::string name(k.name);
    name.resize(11, ' ');
    std::cout << name << k.summary << "\n";
  }
  return 0;
}

WorldKind kind_named(const std::string& name) {
  if (const auto k = world_kind_named(name)) return *k;
  std::string known;
  for (const auto& k : world_kinds()) known += (known.empty() ? "" : ", ") + std::string(k.name);
  throw std::invalid_argument("unknown world kind '" + name + "' (kinds: " + known + ")");
}

int generate(const Args& args) {
  std::string kind, out;
  int seed = -1;
  for (std::size_t i = 1; i < args.size(); ++i) {
    if (args[i] == "--help" || args[i] == "-h") return std::cout << kUsage, 0;
    if (args[i] == "--kind")
      kind = option_value(args, i);
    else if (args[i] == "--seed")
      seed = int_value(args, i);
    else if (args[i] == "--out")
      out = option_value(args, i);
    else
      throw std::invalid_argument("unknown option '" + args[i] + "' (see --help)");
  }
  if (kind.empty() || seed < 0) throw std::invalid_argument("--kind and --seed are required (see --help)");
  const std::string text = to_json(generate_world(kind_named(kind), static_cast<std::uint64_t>(seed))).dump(1) + "\n";
  if (out.empty()) return std::cout << text, 0;
  std::ofstream file(out);
  if (!(file << text)) throw std::invalid_argument("cannot write '" + out + "'");
  return 0;
}

Pose pose_value(const std::string& text) {
  std::istringstream in(text);
  double v[4];
  char comma[3];
  if (!(in >> v[0] >> comma[0] >> v[1] >> comma[1] >> v[2] >> comma[2] >> v[3]) || !(in >> std::ws).eof() ||
      comma[0] != ',' || comma[1] != ',' || comma[2] != ',')
    throw std::invalid_argument("--at expects X,Y,Z,YAW_DEG (4 numbers), got '" + text + "'");
  return {v[0], v[1], v[2], deg_to_rad(v[3])};
}

int render(const Args& args) {
  std::string world, out, at;
  int seed = 1;
  for (std::size_t i = 1; i < args.size(); ++i) {
    if (args[i] == "--help" || args[i] == "-h") return std::cout << kUsage, 0;
    if (args[i] == "--world")
      world = option_value(args, i);
    else if (args[i] == "--at")
      at = option_value(args, i);
    else if (args[i] == "--out")
      out = option_value(args, i);
    else if (args[i] == "--seed")
      seed = int_value(args, i);
    else
      throw std::invalid_argument("unknown option '" + args[i] + "' (see --help)");
  }
  if (world.empty() || at.empty() || out.empty())
    throw std::invalid_argument("--world, --at and --out are required (see --help)");
  const Pose pose = pose_value(at);
  Simulator sim(world_named(world), static_cast<std::uint64_t>(seed));
  sim.reset(pose, FlyingState::hovering);
  if (!cv::imwrite(out, sim.render())) throw std::invalid_argument("cannot write '" + out + "'");
  return 0;
}

}  // namespace

int run_world(const Args& args) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h") return std::cout << kUsage, args.empty() ? 2 : 0;
  if (args[0] == "kinds") return kinds();
  if (args[0] == "generate") return generate(args);
  if (args[0] == "render") return render(args);
  throw std::invalid_argument("unknown subcommand '" + args[0] + "' (see --help)");
}

}  // namespace semvtr::app

// semvtr: semantic visual teach and repeat for drones. One binary, several subcommands.

#include <cstdio>
#include <exception>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "semvtr/core/config.hpp"

namespace semvtr::app {

int run_config(const Args& args) {
  if (!args.empty() && (args[0] == "--help" || args[0] == "-h")) {
    std::cout << "usage: semvtr config [--profile default|paper]\n"
                 "Prints the named configuration profile as JSON.\n";
    return 0;
  }
  std::string profile = "default";
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--profile" && i + 1 < args.size())
      profile = args[++i];
    else
      throw std::invalid_argument("semvtr config: unknown argument '" + args[i] + "'");
  }
  std::cout << to_json(Config::named(profile)).dump(2) << "\n";
  return 0;
}

namespace {

struct Command {
  const char* name;
  const char* summary;
  int (*run)(const Args&);
};

const Command kCommands[] = {
    {"config", "print a configuration profile as JSON", run_config},
    {"experiment", "teach once in a simulated world, repeat N trials, measure", run_experiment},
    {"detect", "print the objects the detector finds in images", run_detect},
    {"flight", "changes: what a repeat found moved, missing or new against its route", run_flight},
    {"fake-bebop", "a fake Bebop 2 on 127.0.0.1 flying the simulator (tests)", run_fake_bebop},
    {"replay", "replay a recorded flight: are its decisions reproduced? under another configuration?", run_replay},
    {"route", "teach-frames / localize / audit: routes from recorded video or images, checked before flight",
     run_route},
    {"serve", "the operator server: browser console, REST API, live streams", run_serve},
    {"world", "generate worlds of six kinds (room, hall, corridor, ...) from a seed", run_world},
};

void usage(std::ostream& out) {
  out << "usage: semvtr COMMAND [ARGS...]\n\n"
         "Semantic visual teach and repeat for drones.\n\ncommands:\n";
  for (const auto& c : kCommands) {
    std::string name = c.name;
    name.resize(18, ' ');
    out << "  " << name << c.summary << "\n";
  }
  out << "\n'semvtr COMMAND --help' describes one command.\n";
}

}  // namespace
}  // namespace semvtr::app

int main(int argc, char** argv) {
  using namespace semvtr::app;
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    usage(std::cout);
    return argc < 2 ? 2 : 0;
  }
  const std::string name = argv[1];
  Args args(argv + 2, argv + argc);
  for (const auto& c : kCommands) {
    if (name != c.name) continue;
    try {
      return c.run(args);
    } catch (const std::exception& e) {
      std::cerr << "semvtr " << name << ": " << e.what() << "\n";
      return 1;
    }
  }
  std::cerr << "semvtr: unknown command '" << name << "'\n\n";
  usage(std::cerr);
  return 2;
}

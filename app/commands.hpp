#pragma once
// The semvtr subcommands. Each takes its own arguments (after the subcommand name) and returns
// the process exit code; each prints its own --help.

#include <string>
#include <vector>

namespace semvtr::app {

using Args = std::vector<std::string>;

int run_config(const Args& args);      // print or check a configuration profile
int run_experiment(const Args& args);  // teach and repeat trials in the simulator
int run_detect(const Args& args);      // run the object detector on image files
int run_fake_bebop(const Args& args);  // a fake Bebop 2 on loopback
int run_flight(const Args& args);      // change reports of recorded repeats
int run_replay(const Args& args);      // replay a recorded flight, check its decisions
int run_route(const Args& args);       // teach a route from / localize in recorded frames
int run_serve(const Args& args);       // the operator server (REST, WebSocket, console)
int run_world(const Args& args);       // generated worlds

}  // namespace semvtr::app

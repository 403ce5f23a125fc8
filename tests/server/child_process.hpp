#pragma once
// A real program (`semvtr serve`, `semvtr fake-bebop`) in a child process for end-to-end tests:
// its stdout and stderr are collected, it is asked to stop with SIGINT and killed if still
// running at destruction.

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

namespace semvtr::test {

class ChildProcess {
 public:
  // Runs args[0] with `args` in `cwd` (empty: this one); `in_child` runs in the child before exec.
  explicit ChildProcess(const std::vector<std::string>& args, const std::string& cwd = "",
                        const std::function<void()>& in_child = {});
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  bool alive();
  pid_t pid() const { return pid_; }
  // SIGINT (the operator's Ctrl-C), then its exit status (128 + signal when killed by one).
  int interrupt();
  std::string output() const;  // stdout and stderr so far
  // The first match of `pattern` in the output within `timeout`: [0] the match, [1...] its groups.
  using Match = std::vector<std::string>;
  std::optional<Match> wait_for(const std::regex& pattern, std::chrono::milliseconds timeout);
  // The last match of `pattern` in the output so far.
  std::optional<Match> last_match(const std::regex& pattern) const;

 private:
  void read_output(int fd);
  pid_t pid_ = -1;
  std::thread reader_;
  mutable std::mutex mutex_;
  std::string output_;
};

// The port and "Bearer <token>" of a `semvtr serve` from the operator URL it prints.
struct ServeAddress {
  std::uint16_t port = 0;
  std::string token;
};
std::optional<ServeAddress> wait_for_serve(ChildProcess& serve, std::chrono::milliseconds timeout);

}  // namespace semvtr::test

#include "child_process.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <stdexcept>

#include "support.hpp"

namespace semvtr::test {

ChildProcess::ChildProcess(const std::vector<std::string>& args, const std::string& cwd,
                           const std::function<void()>& in_child) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  int out[2];
  if (pipe(out) != 0) throw std::runtime_error("pipe failed");
  pid_ = fork();
  if (pid_ < 0) throw std::runtime_error("fork failed");
  if (pid_ == 0) {
    dup2(out[1], STDOUT_FILENO);
    dup2(out[1], STDERR_FILENO);
    close(out[0]);
    close(out[1]);
    if (!cwd.empty() && chdir(cwd.c_str()) != 0) _exit(126);
    if (in_child) in_child();
    execv(argv[0], argv.data());
    _exit(127);
  }
  close(out[1]);
  reader_ = std::thread([this, fd = out[0]] { read_output(fd); });
}

ChildProcess::~ChildProcess() {
  if (pid_ > 0 && alive()) kill(pid_, SIGKILL);
  if (pid_ > 0) waitpid(pid_, nullptr, 0);
  if (reader_.joinable()) reader_.join();
}

bool ChildProcess::alive() { return pid_ > 0 && waitpid(pid_, nullptr, WNOHANG) == 0; }

int ChildProcess::interrupt() {
  kill(pid_, SIGINT);
  int status = 0;
  waitpid(pid_, &status, 0);
  pid_ = -1;
  if (reader_.joinable()) reader_.join();  // the pipe closes with the process: all output is in
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string ChildProcess::output() const {
  std::lock_guard lock(mutex_);
  return output_;
}

namespace {

ChildProcess::Match groups(const std::smatch& m) {
  ChildProcess::Match out;
  for (const auto& g : m) out.push_back(g.str());
  return out;
}

}  // namespace

std::optional<ChildProcess::Match> ChildProcess::wait_for(const std::regex& pattern,
                                                          std::chrono::milliseconds timeout) {
  std::optional<Match> found;
  eventually(
      [&] {
        std::lock_guard lock(mutex_);
        std::smatch m;
        if (std::regex_search(output_, m, pattern)) found = groups(m);
        return found.has_value();
      },
      timeout);
  return found;
}

std::optional<ChildProcess::Match> ChildProcess::last_match(const std::regex& pattern) const {
  std::lock_guard lock(mutex_);
  std::optional<Match> last;
  for (auto it = std::sregex_iterator(output_.begin(), output_.end(), pattern); it != std::sregex_iterator(); ++it)
    last = groups(*it);
  return last;
}

std::optional<ServeAddress> wait_for_serve(ChildProcess& serve, std::chrono::milliseconds timeout) {
  const auto m = serve.wait_for(std::regex(R"(operator: http://127\.0\.0\.1:(\d+)/\?token=(\w+))"), timeout);
  if (!m) return std::nullopt;
  return ServeAddress{static_cast<std::uint16_t>(std::stoi((*m)[1])), "Bearer " + (*m)[2]};
}

void ChildProcess::read_output(int fd) {
  char buffer[4096];
  for (ssize_t n; (n = read(fd, buffer, sizeof buffer)) > 0;) {
    std::lock_guard lock(mutex_);
    output_.append(buffer, static_cast<std::size_t>(n));
  }
  close(fd);
}

}  // namespace semvtr::test

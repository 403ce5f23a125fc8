// A main for the harnesses without libFuzzer (the ctest smoke): runs LLVMFuzzerTestOneInput on
// every file given (or found in a folder given), then on deterministic pseudo-random mutations
// of them. Should an input crash, it is written to ./crash-<program>-<n> first.
//
// Usage: fuzz_smoke_<harness> [--mutations N] [--seed S] FILE|DIR...

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz_support.hpp"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define SEMVTR_REPLAY_SANITIZED
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define SEMVTR_REPLAY_SANITIZED
#endif
#endif
#ifdef SEMVTR_REPLAY_SANITIZED
#include <sanitizer/common_interface_defs.h>
#endif

namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

constexpr std::size_t kMaxSize = 4096;  // as libFuzzer's default -max_len for a small corpus

// The input being run, for the crash handler (which may only make async-signal-safe calls).
const Bytes* g_current = nullptr;
char g_crash_path[512] = "crash";

void write_all(int fd, const void* data, std::size_t size) {
  const ssize_t written = ::write(fd, data, size);
  (void)written;  // nothing more to do in a crash handler
}

void save_current() {
  if (!g_current) return;
  const int fd = ::open(g_crash_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) return;
  write_all(fd, g_current->data(), g_current->size());
  ::close(fd);
  const char note[] = "replay: the crashing input is in ";
  write_all(STDERR_FILENO, note, sizeof note - 1);
  write_all(STDERR_FILENO, g_crash_path, std::strlen(g_crash_path));
  write_all(STDERR_FILENO, "\n", 1);
}

void on_signal(int signal) {
  save_current();
  std::signal(signal, SIG_DFL);
  std::raise(signal);
}

// An uncaught exception or a broken invariant ends in abort(); a sanitizer's own handlers (and
// its report) are left alone, with its death callback saving the input instead.
void install_crash_handlers() {
  std::signal(SIGABRT, on_signal);
  for (int s : {SIGSEGV, SIGBUS, SIGFPE, SIGILL}) {
    struct sigaction old {};
    if (::sigaction(s, nullptr, &old) == 0 && old.sa_handler == SIG_DFL) std::signal(s, on_signal);
  }
#ifdef SEMVTR_REPLAY_SANITIZED
  __sanitizer_set_death_callback(save_current);
#endif
}

void run(const Bytes& input) {
  g_current = &input;
  LLVMFuzzerTestOneInput(input.data(), input.size());
  g_current = nullptr;
}

// splitmix64: the same mutations on every machine and standard library.
struct Random {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15u);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9u;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBu;
    return z ^ (z >> 31);
  }
  std::size_t below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(next() % n); }
};

constexpr std::uint8_t kInteresting[] = {0,    1,   0x7F, 0x80, 0xFF, '%', '"', '\\',
                                         '\n', '{', '}',  '[',  ']',  ':', '0', '-'};

void mutate_once(Bytes& b, const Bytes& other, Random& r) {
  const std::size_t at = r.below(b.size() + 1), n = 1 + r.below(8);
  switch (r.below(7)) {
    case 0:
      if (at < b.size()) b[at] ^= static_cast<std::uint8_t>(1u << r.below(8));
      break;
    case 1:
      if (at < b.size()) b[at] = static_cast<std::uint8_t>(r.next());
      break;
    case 2:
      if (at < b.size()) b[at] = kInteresting[r.below(std::size(kInteresting))];
      break;
    case 3:
      b.insert(b.begin() + static_cast<std::ptrdiff_t>(at), static_cast<std::uint8_t>(r.next()));
      break;
    case 4:
      b.erase(b.begin() + static_cast<std::ptrdiff_t>(at),
              b.begin() + static_cast<std::ptrdiff_t>(std::min(b.size(), at + n)));
      break;
    case 5: {  // repeats a piece
      const Bytes piece(b.begin() + static_cast<std::ptrdiff_t>(at),
                        b.begin() + static_cast<std::ptrdiff_t>(std::min(b.size(), at + n)));
      b.insert(b.begin() + static_cast<std::ptrdiff_t>(r.below(b.size() + 1)), piece.begin(), piece.end());
      break;
    }
    default: {  // splices the tail of another input
      const std::size_t from = r.below(other.size() + 1);
      b.resize(at);
      b.insert(b.end(), other.begin() + static_cast<std::ptrdiff_t>(from), other.end());
    }
  }
  if (b.size() > kMaxSize) b.resize(kMaxSize);
}

Bytes read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(in), {});
}

std::vector<Bytes> read_inputs(const std::vector<std::string>& paths) {
  std::vector<Bytes> out;
  for (const auto& p : paths) {
    if (!fs::is_directory(p)) {
      out.push_back(read_file(p));
      continue;
    }
    std::vector<fs::path> files;  // sorted: the same order, hence the same mutations, everywhere
    for (const auto& e : fs::directory_iterator(p))
      if (e.is_regular_file()) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) out.push_back(read_file(f));
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  long mutations = 0;
  std::uint64_t seed = 1;
  std::vector<std::string> paths;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--mutations" && i + 1 < argc)
      mutations = std::stol(argv[++i]);
    else if (a == "--seed" && i + 1 < argc)
      seed = std::stoull(argv[++i]);
    else
      paths.push_back(a);
  }
  std::snprintf(g_crash_path, sizeof g_crash_path, "crash-%s", fs::path(argv[0]).filename().c_str());
  install_crash_handlers();
  const std::vector<Bytes> inputs = read_inputs(paths);
  if (inputs.empty()) {
    std::fprintf(stderr, "replay: no inputs in the paths given\n");
    return 2;
  }
  const auto start = std::chrono::steady_clock::now();
  for (const Bytes& input : inputs) run(input);
  Random random{seed};
  for (long i = 0; i < mutations; ++i) {
    Bytes b = inputs[random.below(inputs.size())];
    const Bytes& other = inputs[random.below(inputs.size())];
    for (std::size_t k = 1 + random.below(4); k > 0; --k) mutate_once(b, other, random);
    run(b);
  }
  const std::chrono::duration<double> took = std::chrono::steady_clock::now() - start;
  std::printf("replay: %zu inputs and %ld mutations in %.2f s\n", inputs.size(), mutations, took.count());
  return 0;
}

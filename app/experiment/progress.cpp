#include "experiment/progress.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace semvtr::experiment {

std::string format_duration(double seconds) {
  const long t = std::lround(std::max(0.0, seconds));
  char text[32];
  if (t < 60)
    std::snprintf(text, sizeof text, "%lds", t);
  else
    std::snprintf(text, sizeof text, "%ldm%02lds", t / 60, t % 60);
  return text;
}

ProgressLine::ProgressLine(std::ostream& out, bool tty, int total) : out_(out), tty_(tty), total_(total) {}

void ProgressLine::update(int done, int successes, double elapsed_s, const std::string& note) {
  const bool due = done >= total_ || (done - logged_done_) * 10 >= total_ || elapsed_s - logged_s_ >= kLogInterval_s;
  if (!tty_ && !due) return;
  char text[256];
  std::snprintf(text, sizeof text, "[%d/%d trials] %d successes, elapsed %s, ETA %s", done, total_, successes,
                format_duration(elapsed_s).c_str(),
                done > 0 ? format_duration(elapsed_s / done * (total_ - done)).c_str() : "?");
  const std::string line = std::string(text) + (note.empty() ? "" : "; last: " + note);
  if (tty_) {
    out_ << "\r" << line << "\033[K" << std::flush;  // \033[K: clear what a longer line left
    open_ = true;
  } else {
    out_ << line << "\n" << std::flush;
    logged_done_ = done, logged_s_ = elapsed_s;
  }
}

void ProgressLine::finish() {
  if (open_) out_ << "\n" << std::flush;
  open_ = false;
}

}  // namespace semvtr::experiment

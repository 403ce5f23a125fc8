#pragma once
// Progress of a long run on the terminal: trials done of the total, successes so far, elapsed
// time and an estimate of what is left. On a TTY one line rewritten in place; otherwise (CI logs)
// a line every tenth of the work or every 30 s, whichever comes first, and at the end.

#include <ostream>
#include <string>

namespace semvtr::experiment {

class ProgressLine {
 public:
  static constexpr double kLogInterval_s = 30;
  ProgressLine(std::ostream& out, bool tty, int total);
  // `done` of the total finished after `elapsed_s` of wall time, `successes` of them succeeded;
  // `note` says what the last one did.
  void update(int done, int successes, double elapsed_s, const std::string& note);
  void finish();  // ends the line rewritten in place

 private:
  std::ostream& out_;
  bool tty_;
  int total_;
  int logged_done_ = 0;
  double logged_s_ = 0;
  bool open_ = false;  // a line rewritten in place waits for its newline
};

// "45s", "3m05s".
std::string format_duration(double seconds);

}  // namespace semvtr::experiment

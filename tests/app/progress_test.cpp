// The progress line of long experiment runs (experiment/progress.hpp).

#include <catch2/catch.hpp>

#include <algorithm>
#include <sstream>

#include "experiment/progress.hpp"

using semvtr::experiment::ProgressLine;

namespace {

int count(const std::string& s, char c) { return static_cast<int>(std::count(s.begin(), s.end(), c)); }

}  // namespace

TEST_CASE("in a log the progress is a line every tenth of the trials", "[progress]") {
  std::ostringstream out;
  ProgressLine line(out, false, 20);
  for (int done = 1; done <= 20; ++done) line.update(done, done - 1, done * 2.0, "success");
  line.finish();
  CHECK(count(out.str(), '\n') == 10);  // after trials 2, 4, ..., 20
  CHECK(out.str().find("[10/20 trials] 9 successes, elapsed 20s, ETA 20s; last: success\n") != std::string::npos);
  CHECK(out.str().find('\r') == std::string::npos);
}

TEST_CASE("in a log a slow run still reports every 30 s", "[progress]") {
  std::ostringstream out;
  ProgressLine line(out, false, 100);
  line.update(1, 1, 31, "");  // 30 s since the start
  line.update(2, 2, 40, "");  // neither a tenth nor 30 s since
  line.update(3, 3, 62, "");  // 31 s since the last line; 62 s / 3 * 97 left
  CHECK(count(out.str(), '\n') == 2);
  CHECK(out.str().find("[3/100 trials] 3 successes, elapsed 1m02s, ETA 33m25s\n") != std::string::npos);
}

TEST_CASE("on a terminal the progress is one line rewritten in place", "[progress]") {
  std::ostringstream out;
  ProgressLine line(out, true, 4);
  line.update(1, 1, 10, "success");
  line.update(2, 1, 20, "timeout");
  line.finish();
  CHECK(count(out.str(), '\r') == 2);
  CHECK(count(out.str(), '\n') == 1);  // only finish() ends it
  CHECK(out.str().find("[2/4 trials] 1 successes, elapsed 20s, ETA 20s; last: timeout") != std::string::npos);
}

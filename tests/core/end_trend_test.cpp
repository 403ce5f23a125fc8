#include <catch2/catch.hpp>

#include "semvtr/core/end_trend.hpp"

using namespace semvtr;

namespace {

// The end taught 2 m from its objects; the drone starts 4 m from them: seen / taught = 2 / (4 - path).
double ratio_at(double path_m) { return 2.0 / (4.0 - path_m); }

EndTrendConfig on() {
  EndTrendConfig c;
  c.enabled = true;
  return c;
}

EndTrend approach(std::initializer_list<double> paths, EndTrendConfig config = on()) {
  EndTrend trend(config);
  for (double x : paths) trend.add(x, ratio_at(x));
  return trend;
}

}  // namespace

TEST_CASE("exact readings on the approach put the end where 1 over the size ratio reaches 1", "[end_trend]") {
  const std::vector<SizeReading> r{
      {0.5, ratio_at(0.5)}, {1.0, ratio_at(1.0)}, {1.5, ratio_at(1.5)}, {1.75, ratio_at(1.75)}};
  const auto line = fit_size_trend(r, on());
  REQUIRE(line);
  CHECK(line->intercept == Approx(2.0));  // 1/ratio = (4 - x) / 2
  CHECK(line->slope == Approx(-0.5));
  CHECK(line->used == 4);
  CHECK(line->end_path_m() == Approx(2.0));
}

TEST_CASE("the end is reached when the path flown reaches the trend's end", "[end_trend]") {
  const EndTrend trend = approach({0.5, 1.0, 1.5, 1.75});
  REQUIRE(trend.end_path_m());
  CHECK(*trend.end_path_m() == Approx(2.0));
  CHECK_FALSE(trend.reached(1.95));
  CHECK(trend.reached(2.0));
}

TEST_CASE("one reading far off the others' line is left out of the end's trend", "[end_trend]") {
  EndTrend trend = approach({0.5, 1.0, 1.5, 1.75});
  trend.add(1.25, 1.0);  // a look-alike pair reads the taught size 0.75 m short (1/ratio 1 against 1.375)
  REQUIRE(trend.end_path_m());
  CHECK(*trend.end_path_m() == Approx(2.0));
}

TEST_CASE("a small error in one reading moves the end by its share of the fitted line", "[end_trend]") {
  // 1/ratio at 0, 1, 2, 3 m: 2, 1.5, 1.0 + 0.08, 0.5 (residual below max_residual, kept).
  const std::vector<SizeReading> r{{0, 0.5}, {1, 1 / 1.5}, {2, 1 / 1.08}, {3, 2}};
  const auto line = fit_size_trend(r, on());
  REQUIRE(line);
  // Least squares: mean x 1.5, mean y 1.27; Sxy = -2.46, Sxx = 5: slope -0.492, intercept 2.008.
  CHECK(line->slope == Approx(-0.492));
  CHECK(line->intercept == Approx(2.008));
  CHECK(line->end_path_m() == Approx(1.008 / 0.492));  // 2.049 m, 5 cm past the exact line's
}

TEST_CASE("fewer readings than a line needs give no end", "[end_trend]") {
  CHECK_FALSE(approach({0.5, 1.0, 1.5}).end_path_m());
}

TEST_CASE("readings over too short a path flown give no end", "[end_trend]") {
  CHECK_FALSE(approach({1.0, 1.05, 1.1, 1.15, 1.2}).end_path_m());  // 0.2 m of the 0.3 needed
}

TEST_CASE("objects growing smaller as the drone flies give no end", "[end_trend]") {
  EndTrend trend(on());
  for (double x : {0.0, 0.5, 1.0, 1.5}) trend.add(x, 2.0 / (2.0 + x));  // receding from 2 m
  CHECK_FALSE(trend.end_path_m());
}

TEST_CASE("readings of objects more than twice the end's distance away are ignored", "[end_trend]") {
  EndTrend trend(on());
  trend.add(0.0, 0.4);  // 5 m away
  CHECK(trend.readings().empty());
}

TEST_CASE("an end predicted farther ahead than max_ahead_m is not trusted", "[end_trend]") {
  EndTrendConfig c = on();
  c.max_ahead_m = 0.2;
  CHECK_FALSE(approach({0.5, 1.0, 1.5, 1.75}, c).end_path_m());  // 0.25 m past the last reading
}

TEST_CASE("only the most recent readings make the end's trend", "[end_trend]") {
  EndTrendConfig c = on();
  c.max_points = 4;
  EndTrend trend = approach({0.0, 0.25}, c);
  trend.add(0.5, ratio_at(0.5) * 1.5);  // these three drop out as the later four come
  for (double x : {1.0, 1.25, 1.5, 1.75}) trend.add(x, ratio_at(x));
  CHECK(trend.readings().size() == 4);
  REQUIRE(trend.end_path_m());
  CHECK(*trend.end_path_m() == Approx(2.0));
}

TEST_CASE("the end's trend switched off keeps no readings", "[end_trend]") {
  EndTrendConfig config;
  config.enabled = false;
  EndTrend trend(config);
  trend.add(1.0, 0.9);
  CHECK(trend.readings().empty());
  CHECK_FALSE(trend.end_path_m());
}

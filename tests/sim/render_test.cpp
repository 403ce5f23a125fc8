// The camera picture: worlds without pictures as before, pictures where the pinhole projection
// puts them (simulator.hpp), alpha, occlusion, and the light of render.lighting.

#include <cmath>
#include <cstdint>
#include <numbers>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "picture_fixtures.hpp"
#include "semvtr/core/angles.hpp"
#include "semvtr/drone/simulator.hpp"

using namespace semvtr;
using namespace semvtr::test;
using nlohmann::json;

namespace {

constexpr double kPi = std::numbers::pi;
// The default camera: 856 x 480, hfov 80 deg.
const double kFocal = 428 / std::tan(deg_to_rad(40));
const Pose kFacingEast{2, 3, 1, 0};  // level with the picture centres below

cv::Mat render(const World& w, const Pose& at, std::uint64_t seed = 1) {
  Simulator sim(w, seed);
  sim.reset(at, FlyingState::hovering);
  return sim.render();
}

cv::Mat render_json(const json& j, const Pose& at = kFacingEast) { return render(picture_world(j), at); }

json room_with(std::initializer_list<json> objects, const json& lighting = nullptr) {
  json j = empty_room();
  for (const auto& o : objects) j["objects"].push_back(o);
  if (!lighting.is_null()) j["render"]["lighting"] = lighting;
  return j;
}

// Pixels of `image` equal to `bgr`.
cv::Mat pixels_of(const cv::Mat& image, cv::Scalar bgr) {
  cv::Mat mask;
  cv::inRange(image, bgr, bgr, mask);
  return mask;
}

std::uint64_t fnv1a(const cv::Mat& m) {
  std::uint64_t h = 1469598103934665603ull;
  for (int r = 0; r < m.rows; ++r) {
    const uchar* p = m.ptr(r);
    for (std::size_t i = 0; i < m.cols * m.elemSize(); ++i) h = (h ^ p[i]) * 1099511628211ull;
  }
  return h;
}

const cv::Scalar kGreen(0, 255, 0), kRed(0, 0, 255), kBlue(255, 0, 0);

json green_billboard(Point3 at = {5, 3, 0.5}, Point3 size = {1, 0.1, 1}) {
  return picture_object("green", solid_picture("green-100x200.png", 100, 200, kGreen), "camera", at, size);
}

// A square poster 0.5 m wide, its centre level with the camera, 4 m east of it, turned by yaw_deg.
json green_poster(double yaw_deg) {
  return picture_object("poster", solid_picture("green-square.png", 100, 100, kGreen), "yaw", {6, 3, 0.75},
                        {0.5, 0.05, 0.5}, yaw_deg);
}

}  // namespace

TEST_CASE("a world without pictures renders pixel-identical to the flat-box renderer", "[render]") {
  // Hashes of frames rendered by the renderer before pictures existed (commit f6f2eb6).
  const std::pair<Pose, std::uint64_t> frames[] = {{{2.5, 3.0, 1.5, kPi / 2}, 0x9657ef99487cb021ull},
                                                   {{2.5, 0.8, 1.5, kPi / 2}, 0x5971fee1a010050aull},
                                                   {{7.5, 4.8, 1.5, -kPi / 2}, 0x5d1e0b7cac23540aull},
                                                   {{1.0, 1.0, 1.0, 0.3}, 0x61be037915a49ed7ull}};
  for (const auto& [pose, hash] : frames) {
    INFO("pose " << pose.x << ", " << pose.y << ", " << pose.z << ", " << pose.yaw);
    CHECK(fnv1a(render(default_world(), pose)) == hash);
  }
}

TEST_CASE("a billboard is drawn where the pinhole projection puts the fitted picture", "[render][picture]") {
  // 100 x 200 px into 1 x 1 m: 0.5 m wide, 1 m high, base at 0.5 m, 3 m ahead of the camera.
  const cv::Rect drawn = cv::boundingRect(pixels_of(render_json(room_with({green_billboard()})), kGreen));
  CHECK(drawn.x == Approx(428 - kFocal * 0.25 / 3).margin(2));
  CHECK(drawn.br().x == Approx(428 + kFocal * 0.25 / 3).margin(2));
  CHECK(drawn.y == Approx(240 - kFocal * 0.5 / 3).margin(2));
  CHECK(drawn.br().y == Approx(240 + kFocal * 0.5 / 3).margin(2));
}

TEST_CASE("a tuxpaint stamp's opaque pixels land on the projection of their part of the picture", "[render][picture]") {
  require_stamps();
  const cv::Mat stamp = cv::imread(kStamps + "town/roadsigns/stop.png", cv::IMREAD_UNCHANGED);
  REQUIRE(stamp.channels() == 4);
  cv::Mat alpha;
  cv::extractChannel(stamp, alpha, 3);
  const cv::Rect opaque = cv::boundingRect(alpha > 128);
  json o = green_billboard();
  o["appearance"]["image"] = "tuxpaint:town/roadsigns/stop.png";
  const World with = picture_world(room_with({o}));
  const World without = picture_world(room_with({}));
  cv::Mat diff;
  cv::absdiff(render(with, kFacingEast), render(without, kFacingEast), diff);
  cv::Mat changed;
  cv::inRange(diff, cv::Scalar::all(0), cv::Scalar::all(40), changed);
  const cv::Rect drawn = cv::boundingRect(changed == 0);
  // Metres per stamp pixel, the picture centred on the object, bottom on its base (z 0.5).
  const double m = std::min(1.0 / stamp.cols, 1.0 / stamp.rows), top = 0.5 + m * stamp.rows;
  const auto u = [&](double px) { return 428 + kFocal * (px - 0.5 * stamp.cols) * m / 3; };
  const auto v = [&](double py) { return 240 + kFocal * (1.0 - (top - m * py)) / 3; };
  CHECK(drawn.x == Approx(u(opaque.x)).margin(2));
  CHECK(drawn.br().x == Approx(u(opaque.br().x)).margin(2));
  CHECK(drawn.y == Approx(v(opaque.y)).margin(2));
  CHECK(drawn.br().y == Approx(v(opaque.br().y)).margin(2));
}

TEST_CASE("a picture's transparent pixels keep the background", "[render][picture]") {
  cv::Mat half(200, 100, CV_8UC4, cv::Scalar(0, 255, 0, 255));
  half(cv::Rect(0, 0, 50, 200)).setTo(cv::Scalar(0, 255, 0, 0));
  json o = green_billboard();
  o["appearance"]["image"] = write_picture("half-clear.png", half);
  const cv::Mat with = render_json(room_with({o}));
  const cv::Mat without = render_json(room_with({}));
  const cv::Rect left(392, 170, 30, 140), right(434, 170, 30, 140);  // inside each half of the drawn rectangle
  CHECK(cv::norm(with(left), without(left), cv::NORM_INF) == 0);
  CHECK(cv::countNonZero(pixels_of(with(right), kGreen)) == right.area());
}

TEST_CASE("a yaw picture seen edge-on covers almost nothing", "[render][picture]") {
  const int front = cv::countNonZero(pixels_of(render_json(room_with({green_poster(90)})), kGreen));
  REQUIRE(front > 2000);
  CHECK(cv::countNonZero(pixels_of(render_json(room_with({green_poster(0)})), kGreen)) < 0.01 * front);
}

TEST_CASE("a yaw picture seen 60 degrees off its normal is half as wide", "[render][picture]") {
  const cv::Rect front = cv::boundingRect(pixels_of(render_json(room_with({green_poster(90)})), kGreen));
  const cv::Rect oblique = cv::boundingRect(pixels_of(render_json(room_with({green_poster(30)})), kGreen));
  REQUIRE(front.width == Approx(kFocal * 0.5 / 4).margin(2));
  CHECK(double(oblique.width) / front.width == Approx(0.5).margin(0.04));
  CHECK(oblique.height == Approx(front.height).margin(2));
}

TEST_CASE("a yaw picture seen from behind is mirrored", "[render][picture]") {
  cv::Mat two(100, 100, CV_8UC4, cv::Scalar(255, 0, 0, 255));      // blue right half
  two(cv::Rect(0, 0, 50, 100)).setTo(cv::Scalar(0, 0, 255, 255));  // red left half
  // Yaw 90: spans south to north, read from the east (its -y side).
  const json j =
      room_with({picture_object("sign", write_picture("red-blue.png", two), "yaw", {5, 3, 0.5}, {1, 0.05, 1}, 90)});
  const cv::Mat front = render_json(j, {8, 3, 1, kPi});  // from the east, facing west
  const cv::Mat back = render_json(j, {2, 3, 1, 0});     // from the west, facing east
  CHECK(front.at<cv::Vec3b>(240, 410) == cv::Vec3b(0, 0, 255));
  CHECK(front.at<cv::Vec3b>(240, 446) == cv::Vec3b(255, 0, 0));
  CHECK(back.at<cv::Vec3b>(240, 410) == cv::Vec3b(255, 0, 0));
  CHECK(back.at<cv::Vec3b>(240, 446) == cv::Vec3b(0, 0, 255));
}

TEST_CASE("a wall hides a picture behind it", "[render][picture]") {
  json j = room_with({green_billboard({6, 3, 0.5})});
  REQUIRE(cv::countNonZero(pixels_of(render_json(j), kGreen)) > 1000);
  j["walls"].push_back({{"id", "screen"}, {"from", {4.0, 2.0}}, {"to", {4.0, 4.0}}, {"height_m", 2.5}});
  CHECK(cv::countNonZero(pixels_of(render_json(j), kGreen)) == 0);
}

TEST_CASE("a nearer picture hides a farther one, whatever the file's order", "[render][picture]") {
  const json near =
      picture_object("near", solid_picture("red.png", 10, 10, kRed), "camera", {4, 3, 0.7}, {0.6, 0.6, 0.6});
  const json far = picture_object("far", solid_picture("green.png", 10, 10, kGreen), "camera", {7, 3, 0}, {2, 2, 2});
  CHECK(render_json(room_with({near, far})).at<cv::Vec3b>(240, 428) == cv::Vec3b(0, 0, 255));
  CHECK(render_json(room_with({far, near})).at<cv::Vec3b>(240, 428) == cv::Vec3b(0, 0, 255));
}

TEST_CASE("an exposure of 0.5 halves every pixel", "[render][light]") {
  const cv::Mat full = render_json(room_with({green_billboard()}, {{"exposure", 1.0}}));
  const cv::Mat half = render_json(room_with({green_billboard()}, {{"exposure", 0.5}}));
  cv::Mat expected;
  full.convertTo(expected, CV_8U, 0.5);
  CHECK(cv::norm(half, expected, cv::NORM_INF) <= 1);
  CHECK(half.at<cv::Vec3b>(240, 428) == cv::Vec3b(0, 128, 0));
}

TEST_CASE("tint multiplies red, green and blue (the picture is BGR)", "[render][light]") {
  const cv::Mat plain = render_json(room_with({green_billboard()}, {{"exposure", 1.0}}));
  const cv::Mat tinted = render_json(room_with({green_billboard()}, {{"tint", {1.0, 0.5, 0.25}}}));
  cv::Mat expected;
  cv::multiply(plain, cv::Scalar(0.25, 0.5, 1.0), expected);
  CHECK(cv::norm(tinted, expected, cv::NORM_INF) <= 1);
}

TEST_CASE("a spot brightens the floor within its radius and not outside", "[render][light]") {
  const json spot = {{"position", {5.0, 3.0}}, {"radius_m", 1.0}, {"gain", 2.0}};
  const cv::Mat plain = render_json(room_with({}, {{"exposure", 1.0}}));
  const cv::Mat lit = render_json(room_with({}, {{"spots", {spot}}}));
  // The floor at (5, 3), 3 m ahead and 1 m below the camera; and at (8, 3), 3 m from the spot.
  const cv::Point centre(428, int(240 + kFocal / 3)), outside(428, int(240 + kFocal / 6));
  const cv::Vec3b &p = plain.at<cv::Vec3b>(centre), &l = lit.at<cv::Vec3b>(centre);
  for (int k = 0; k < 3; ++k) CHECK(double(l[k]) / p[k] == Approx(2.0).margin(0.05));
  CHECK(lit.at<cv::Vec3b>(outside) == plain.at<cv::Vec3b>(outside));
}

TEST_CASE("a spot brightens a picture standing within its radius", "[render][light]") {
  const json spot = {{"position", {5.0, 3.0}}, {"radius_m", 1.0}, {"gain", 2.0}};
  json o = green_billboard();
  o["appearance"]["image"] = solid_picture("dark-green.png", 100, 200, {0, 100, 0});
  CHECK(render_json(room_with({o}, {{"spots", {spot}}})).at<cv::Vec3b>(240, 428) == cv::Vec3b(0, 200, 0));
  o["position"] = {5.0, 4.5, 0.5};  // 1.5 m from the spot
  const cv::Mat outside = render_json(room_with({o}, {{"spots", {spot}}}));
  CHECK(cv::countNonZero(pixels_of(outside, {0, 100, 0})) > 1000);
}

TEST_CASE("sensor noise has the configured sigma", "[render][light]") {
  const cv::Mat plain = render_json(room_with({}, {{"exposure", 1.0}}));
  const cv::Mat noisy = render_json(room_with({}, {{"noise_sigma", 6.0}}));
  cv::Mat a, b;
  plain(cv::Rect(0, 380, 856, 100)).convertTo(a, CV_32F);  // floor: far from 0 and 255
  noisy(cv::Rect(0, 380, 856, 100)).convertTo(b, CV_32F);
  cv::Scalar mean, sd;
  const cv::Mat difference = b - a;
  cv::meanStdDev(difference.reshape(1), mean, sd);
  CHECK(mean[0] == Approx(0).margin(0.2));
  CHECK(sd[0] == Approx(6.0).margin(0.25));
}

TEST_CASE("sensor noise repeats per seed and time and changes with either", "[render][light]") {
  const World w = picture_world(room_with({}, {{"noise_sigma", 6.0}}));
  CHECK(cv::norm(render(w, kFacingEast, 3), render(w, kFacingEast, 3), cv::NORM_INF) == 0);
  CHECK(cv::norm(render(w, kFacingEast, 3), render(w, kFacingEast, 4), cv::NORM_INF) > 0);
  Simulator sim(w, 3);
  sim.reset(kFacingEast, FlyingState::hovering);
  const cv::Mat first = sim.render();
  sim.step({}, 1.0 / 30);
  sim.reset(kFacingEast, FlyingState::hovering);
  CHECK(cv::norm(first, sim.render(), cv::NORM_INF) > 0);
}

TEST_CASE("sensor noise draws nothing from the detector's generator", "[render][light]") {
  World plain = default_world(), noisy = default_world();
  noisy.render.lighting = Lighting{};
  noisy.render.lighting->noise_sigma = 6;
  Simulator a(plain, 9), b(noisy, 9);
  for (auto* sim : {&a, &b}) sim->reset({2.5, 3.0, 1.5, kPi / 2}, FlyingState::hovering), sim->render();
  const auto da = a.detect();
  REQUIRE(!da.empty());
  CHECK(da == b.detect());
}

TEST_CASE("a picture crossing the near plane shows only its part in front of the camera", "[render][picture]") {
  // 2 m long, 0.5 m to the camera's left, from 1 m behind it to 1 m ahead: its far end at
  // u = 428 - f 0.5 / 1.
  const json j = room_with({picture_object("rail", solid_picture("green-100x50.png", 100, 50, kGreen), "yaw",
                                           {2, 3.5, 0.5}, {2, 0.05, 1}, 0)});
  const cv::Mat green = pixels_of(render_json(j), kGreen);
  const int far_end = int(428 - kFocal * 0.5);
  CHECK(cv::countNonZero(green(cv::Rect(0, 0, far_end - 2, 480))) > 10000);
  CHECK(cv::countNonZero(green(cv::Rect(far_end + 2, 0, 856 - far_end - 2, 480))) == 0);
}

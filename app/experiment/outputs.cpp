#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <numeric>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "experiment.hpp"
#include "semvtr/core/angles.hpp"
#include "semvtr/core/mission.hpp"
#include "semvtr/core/route_audit.hpp"
#include "stats.hpp"

namespace semvtr::experiment {
namespace {

struct Summary {
  int trials = 0, successes = 0;
  double success_rate = 0, median_error = 0, mean_time = 0, median_time = 0, mean_reloc = 0;
  std::map<std::string, int> outcomes;
};

Summary summarize(const Result& r) {
  Summary s;
  std::vector<double> errors, times, reloc;
  for (const auto& t : r.trials) {
    ++s.trials;
    ++s.outcomes[t.outcome];
    if (t.outcome == "success")
      ++s.successes, errors.push_back(t.endpoint_error_m), times.push_back(t.completion_time_s);
    if (t.relocalized_after_s >= 0) reloc.push_back(t.relocalized_after_s);
  }
  s.success_rate = s.trials ? static_cast<double>(s.successes) / s.trials : 0;
  s.median_error = median(errors);
  s.mean_time = mean(times);
  s.median_time = median(times);
  s.mean_reloc = mean(reloc);
  return s;
}

cv::Scalar outcome_colour(const std::string& outcome) {
  if (outcome == "success") return {60, 170, 60};
  if (outcome == "wrong_end") return {0, 140, 255};
  if (outcome == "timeout") return {200, 80, 200};
  return {40, 40, 220};  // collision, left_arena
}

// The teach flight's heading error (AHRS - truth), when the keyframes carry both.
double teach_heading_bias_deg(const Route& route) {
  if (route.keyframes.empty()) return 0.0;
  const auto& k = route.keyframes.front();
  if (!k.heading_rad || !k.T_world_body) return 0.0;
  return rad_to_deg(heading_turn(*k.heading_rad, k.T_world_body->yaw));
}

nlohmann::json detector_json(const Result& result, const Options& options) {
  if (!result.detector)
    return {{"kind", "world_model"},
            {"rate_hz", options.repeat_world.detector.rate_hz},
            {"latency_ms", 0},
            {"timing", "world"}};
  const DetectorRecord& d = *result.detector;
  return {{"kind", kind_name(d.config.kind)},
          {"description", d.description},
          {"model", d.config.model_path},
          {"threshold", d.config.confidence_threshold},
          {"input_width", d.config.input_width},
          {"input_height", d.config.input_height},
          {"rate_hz", d.rate_hz},
          {"latency_ms", d.latency_ms},
          {"timing", d.measured ? "measured" : "configured"},
          {"render_ms", d.render_ms}};
}

// "ssd_onnx models/... 300x300 cpu, threshold 0.40: 25.0 frames/s, latency 40.0 ms (measured)".
std::string detector_text(const Result& result, const Options& options) {
  char text[512];
  if (!result.detector) {
    std::snprintf(text, sizeof text, "the world's detector model at %.1f frames/s, no latency",
                  options.repeat_world.detector.rate_hz);
    return text;
  }
  const DetectorRecord& d = *result.detector;
  std::snprintf(text, sizeof text, "%s, threshold %.2f: %.1f frames/s, latency %.1f ms (%s%s)", d.description.c_str(),
                d.config.confidence_threshold, d.rate_hz, d.latency_ms, d.measured ? "measured" : "configured",
                d.measured ? (", rendering " + std::to_string(std::lround(d.render_ms)) + " ms a frame").c_str() : "");
  return text;
}

}  // namespace

nlohmann::json to_json(const Result& result, const Options& options) {
  const Summary s = summarize(result);
  nlohmann::json trials = nlohmann::json::array();
  for (const auto& t : result.trials) {
    trials.push_back(
        {{"seed", t.seed},
         {"start", {{"x", t.start.x}, {"y", t.start.y}, {"z", t.start.z}, {"yaw_deg", rad_to_deg(t.start.yaw)}}},
         {"outcome", t.outcome},
         {"detail", t.detail},
         {"endpoint_error_m", t.endpoint_error_m},
         {"completion_time_s", t.completion_time_s},
         {"relocalized_after_s", t.relocalized_after_s},
         {"route_fraction", t.route_fraction},
         {"detector_frames", t.detector_frames},
         {"detections", t.detections}});
    if (!t.flight.empty()) trials.back()["flight"] = t.flight;
  }
  nlohmann::json blind = nlohmann::json::array();
  for (const auto& b : blind_stretches(result.teach.route, options.config.mission))
    blind.push_back({{"after_keyframe", b.after.value}, {"from_s", b.from_s}, {"to_s", b.to_s}});
  return {{"teach",
           {{"world", options.teach_world.name},
            {"keyframes", result.teach.route.size()},
            {"path_length_m", result.teach.path_length_m},
            {"duration_s", result.teach.duration_s},
            {"heading_bias_deg", teach_heading_bias_deg(result.teach.route)},
            {"blind_stretches", blind},
            {"detector_frames", result.teach.detector_frames},
            {"detections", result.teach.detections}}},
          {"detector", detector_json(result, options)},
          {"repeat_world", options.repeat_world.name},
          {"profile", options.config.profile},
          {"config", semvtr::to_json(options.config)},
          {"seed", options.seed},
          {"trials", trials},
          {"summary",
           {{"trials", s.trials},
            {"successes", s.successes},
            {"success_rate", s.success_rate},
            {"median_endpoint_error_m", s.median_error},
            {"mean_completion_time_s", s.mean_time},
            {"median_completion_time_s", s.median_time},
            {"mean_relocalized_after_s", s.mean_reloc},
            {"outcomes", s.outcomes},
            {"wall_s", result.wall_s}}}};
}

std::string report_markdown(const Result& result, const Options& options) {
  const Summary s = summarize(result);
  std::ostringstream md;
  md.setf(std::ios::fixed);
  md.precision(2);
  md << "# Experiment: teach " << options.teach_world.name << ", repeat " << options.repeat_world.name << " (profile "
     << options.config.profile << ")\n\n"
     << "Taught " << result.teach.route.size() << " keyframes over " << result.teach.path_length_m << " m in "
     << result.teach.duration_s << " s (" << result.teach.detector_frames << " detector frames, "
     << result.teach.detections << " detections). Seed " << options.seed << ".\n\n"
     << "Detector: " << detector_text(result, options) << ".\n\n"
     << "| trials | successes | success rate | median endpoint error (m) | mean completion time (s) | median "
        "completion time (s) | mean time to relocalize (s) |\n"
     << "|---|---|---|---|---|---|---|\n"
     << "| " << s.trials << " | " << s.successes << " | " << 100.0 * s.success_rate << " % | " << s.median_error
     << " | " << s.mean_time << " | " << s.median_time << " | " << s.mean_reloc << " |\n\n"
     << "Outcomes:";
  for (const auto& [k, v] : s.outcomes) md << " " << k << " " << v << ";";
  md << "\n\n| trial | seed | start (x, y, z, yaw) | outcome | endpoint error (m) | time (s) | relocalized after (s) | "
        "route done | detector frames | detections |\n"
     << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < result.trials.size(); ++i) {
    const auto& t = result.trials[i];
    md << "| " << i << " | " << t.seed << " | (" << t.start.x << ", " << t.start.y << ", " << t.start.z << ", "
       << std::lround(rad_to_deg(t.start.yaw)) << "°) | " << t.outcome
       << (t.detail.empty() ? "" : " (" + t.detail + ")") << " | " << t.endpoint_error_m << " | " << t.completion_time_s
       << " | " << t.relocalized_after_s << " | " << std::lround(100 * t.route_fraction) << " % | " << t.detector_frames
       << " | " << t.detections << " |\n";
  }
  return md.str();
}

void plot_trajectories(const Result& result, const World& world, const std::string& path) {
  const double scale = 90;  // pixels per metre
  const int margin = 40;
  const double w_m = world.arena.max.x - world.arena.min.x, h_m = world.arena.max.y - world.arena.min.y;
  cv::Mat img(static_cast<int>(h_m * scale) + 2 * margin + 30, static_cast<int>(w_m * scale) + 2 * margin, CV_8UC3,
              cv::Scalar(255, 255, 255));
  const auto px = [&](double x, double y) {
    return cv::Point(static_cast<int>(margin + (x - world.arena.min.x) * scale),
                     static_cast<int>(margin + (world.arena.max.y - y) * scale));
  };
  cv::rectangle(img, px(world.arena.min.x, world.arena.min.y), px(world.arena.max.x, world.arena.max.y), {0, 0, 0}, 2);
  for (const auto& wall : world.walls)
    cv::line(img, px(wall.from.x, wall.from.y), px(wall.to.x, wall.to.y), {30, 30, 30}, 5);
  for (const auto& o : world.objects) {
    const cv::Point c = px(o.position.x, o.position.y);
    const int hw = std::max(3, static_cast<int>(o.size.x * scale / 2)),
              hd = std::max(3, static_cast<int>(o.size.y * scale / 2));
    cv::rectangle(img, {c.x - hw, c.y - hd}, {c.x + hw, c.y + hd}, {150, 150, 150}, cv::FILLED);
    cv::putText(img, o.class_name, {c.x - hw, c.y - hd - 3}, cv::FONT_HERSHEY_SIMPLEX, 0.35, {80, 80, 80}, 1,
                cv::LINE_AA);
  }
  for (const auto& t : result.trials) {
    std::vector<cv::Point> pts;
    for (std::size_t i = 0; i < t.path.size(); i += 3) pts.push_back(px(t.path[i].x, t.path[i].y));
    if (!t.path.empty()) pts.push_back(px(t.path.back().x, t.path.back().y));
    cv::polylines(img, pts, false, outcome_colour(t.outcome), 1, cv::LINE_AA);
    const cv::Point s = px(t.start.x, t.start.y);
    const cv::Point head = px(t.start.x + 0.35 * std::cos(t.start.yaw), t.start.y + 0.35 * std::sin(t.start.yaw));
    cv::arrowedLine(img, s, head, outcome_colour(t.outcome), 2, cv::LINE_AA, 0, 0.4);
  }
  std::vector<cv::Point> taught;
  for (const auto& p : result.teach.path) taught.push_back(px(p.x, p.y));
  cv::polylines(img, taught, false, {200, 60, 0}, 4, cv::LINE_AA);
  const auto& end = world.teach.path.back();
  cv::circle(img, px(end.x, end.y), static_cast<int>(world.repeat.success_radius_m * scale), {200, 60, 0}, 1,
             cv::LINE_AA);
  int x = margin;
  const int y = img.rows - 12;
  for (const char* o : {"success", "wrong_end", "timeout", "collision"}) {
    cv::line(img, {x, y - 4}, {x + 20, y - 4}, outcome_colour(o), 3);
    cv::putText(img, o, {x + 25, y}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
    x += 130;
  }
  cv::line(img, {x, y - 4}, {x + 20, y - 4}, {200, 60, 0}, 4);
  cv::putText(img, "taught path", {x + 25, y}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  cv::imwrite(path, img);
}

void plot_times(const Result& result, const std::string& path) {
  std::vector<double> times;
  for (const auto& t : result.trials)
    if (t.outcome == "success") times.push_back(t.completion_time_s);
  cv::Mat img(320, 640, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 50, bottom = 280, width = 560, height = 240;
  cv::line(img, {left, bottom}, {left + width, bottom}, {0, 0, 0}, 1);
  cv::line(img, {left, bottom}, {left, bottom - height}, {0, 0, 0}, 1);
  cv::putText(img, "completion time of successful trials (s)", {left + 120, 310}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
              {0, 0, 0}, 1, cv::LINE_AA);
  if (times.empty()) {
    cv::putText(img, "no successful trial", {left + 180, 150}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {0, 0, 200}, 1,
                cv::LINE_AA);
    cv::imwrite(path, img);
    return;
  }
  const double lo = std::floor(*std::min_element(times.begin(), times.end()));
  const double hi = std::ceil(*std::max_element(times.begin(), times.end())) + 1;
  const int bins = std::clamp(static_cast<int>(hi - lo), 5, 40);
  std::vector<int> count(static_cast<std::size_t>(bins), 0);
  for (double t : times)
    ++count[static_cast<std::size_t>(std::min(bins - 1, static_cast<int>((t - lo) / (hi - lo) * bins)))];
  const int top = *std::max_element(count.begin(), count.end());
  const int bw = width / bins;
  for (int b = 0; b < bins; ++b) {
    const int h = count[static_cast<std::size_t>(b)] * height / std::max(1, top);
    cv::rectangle(img, {left + b * bw + 1, bottom - h}, {left + (b + 1) * bw - 1, bottom}, {200, 120, 40}, cv::FILLED);
  }
  for (int b = 0; b <= bins; b += std::max(1, bins / 8)) {
    const double v = lo + (hi - lo) * b / bins;
    cv::putText(img, std::to_string(static_cast<int>(std::lround(v))), {left + b * bw - 8, bottom + 16},
                cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0}, 1, cv::LINE_AA);
  }
  cv::putText(img, std::to_string(top), {left - 30, bottom - height + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0}, 1,
              cv::LINE_AA);
  cv::imwrite(path, img);
}

// One line per taught keyframe: where it was taught (true pose), the vehicle's own heading and
// altitude, and its objects; how a trial's matched keyframe maps back to a place.
void write_teach_log(const Route& route, const std::string& path) {
  std::ofstream out(path);
  for (std::size_t i = 0; i < route.keyframes.size(); ++i) {
    const Keyframe& kf = route.keyframes[i];
    nlohmann::json j = {{"index", i}, {"t", kf.timestamp_s}};
    if (kf.T_world_body)
      j["pose"] = {{"x", kf.T_world_body->x},
                   {"y", kf.T_world_body->y},
                   {"z", kf.T_world_body->z},
                   {"yaw_deg", rad_to_deg(kf.T_world_body->yaw)}};
    if (kf.heading_rad) j["heading_deg"] = rad_to_deg(*kf.heading_rad);
    if (kf.altitude_m) j["altitude_m"] = *kf.altitude_m;
    if (kf.odometer_m) j["odometer_m"] = *kf.odometer_m;
    j["objects"] = nlohmann::json::array();
    for (const auto& o : kf.scene.objects)
      j["objects"].push_back({{"class", o.class_name}, {"box", {o.box.x1, o.box.y1, o.box.x2, o.box.y2}}});
    out << j.dump() << '\n';
  }
}

void write_outputs(const Result& result, const Options& options) {
  const std::string& dir = options.out_dir;
  write_teach_log(result.teach.route, dir + "/teach.jsonl");
  // The taught route's audit, to set its look-alikes against where the repeats ended wrongly.
  std::ofstream(dir + "/audit.json") << semvtr::to_json(audit_route(result.teach.route, options.config)).dump() << '\n';
  std::ofstream(dir + "/results.json") << to_json(result, options).dump(2) << '\n';
  std::ofstream(dir + "/report.md") << report_markdown(result, options);
  plot_trajectories(result, options.repeat_world, dir + "/trajectories.png");
  plot_times(result, dir + "/times.png");
}

}  // namespace semvtr::experiment

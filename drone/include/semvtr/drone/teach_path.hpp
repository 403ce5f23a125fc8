#pragma once
// The route a simulated pilot teaches (a world's `teach` block) and an autopilot that flies it.
//
// The path runs through the waypoints in order; each corner is rounded by a circular arc of
// corner_radius_m tangent to both segments (smaller when a segment is too short to hold it), so
// the path is lines and arcs with a continuous heading. Arc length s runs from 0 at the first
// waypoint to length_m() at the last. World frame as in world.hpp; yaw in radians.

#include <vector>

#include "semvtr/core/types.hpp"
#include "semvtr/drone/world.hpp"

namespace semvtr {

class TeachPath {
 public:
  explicit TeachPath(const TeachSpec& teach);

  double length_m() const { return length_m_; }
  double altitude_m() const { return altitude_m_; }
  // Pose on the path at arc length s (clamped to [0, length]): at the teach altitude, facing
  // along the path.
  Pose pose_at(double s) const;
  // Signed curvature at s, 1/m, positive turning left (counter-clockwise).
  double curvature_at(double s) const;

  // The closest path point to p with s in [s_min, s_max]: its arc length and p's signed offset
  // from the path (metres, positive to the left of the direction of travel).
  struct Projection {
    double s = 0;
    double lateral_m = 0;
  };
  Projection project(const Point2& p, double s_min, double s_max) const;

  // Poses every `spacing_m` from 0 to length (the last one exactly at the end).
  std::vector<Pose> sample(double spacing_m) const;

 private:
  // A piece of constant curvature (0 for a line) starting at arc length s0.
  struct Piece {
    Point2 start;
    double heading = 0, length = 0, curvature = 0, s0 = 0;
    Point2 at(double t) const;
  };
  const Piece& piece_at(double s) const;

  std::vector<Piece> pieces_;
  double length_m_ = 0;
  double altitude_m_ = 0;
};

// Where a teach starts, the one answer for the simulator, the autopilot, the experiment and the
// server's reset: the first waypoint at the teach altitude, facing along the path (TeachPath's
// pose at 0). Without two distinct waypoints: the first one (or the origin), facing +x.
Pose teach_start_pose(const TeachSpec& teach);

// Flies a world's teach path at its speed and altitude, facing along it, by closed-loop velocity
// commands from the ground-truth pose (simulator only): feed-forward of the path's curvature
// looked ahead by the response time, plus feedback on lateral, heading and altitude error.
// Starts at the path's start; follows progress along the path locally, so a route that passes a
// place twice is flown in order.
class TeachAutopilot {
 public:
  static constexpr double kLateralGain = 2.0;   // 1/s: lateral speed per metre off the path
  static constexpr double kHeadingGain = 2.0;   // 1/s: yaw rate per radian of heading error
  static constexpr double kAltitudeGain = 1.5;  // 1/s: climb rate per metre of altitude error
  static constexpr double kStopGain = 1.0;      // 1/s: speed per metre left, near the end
  static constexpr double kFinished_m = 0.03;   // finished this close to the end

  explicit TeachAutopilot(const World& world);

  const TeachPath& path() const { return path_; }
  Pose start_pose() const { return path_.pose_at(0); }  // teach_start_pose of the world's teach
  // How long the teach flight takes at the teach speed, seconds.
  double duration_s() const { return path_.length_m() / speed_mps_; }
  // The command for the vehicle at T_world_body; hover once finished.
  VelocityCommand command(const Pose& T_world_body);
  double progress_m() const { return progress_m_; }
  bool finished() const { return finished_; }

 private:
  TeachPath path_;
  double speed_mps_, max_speed_mps_, max_yaw_rate_rps_, response_time_s_;
  double progress_m_ = 0;
  bool finished_ = false;
};

}  // namespace semvtr

#pragma once
// The manoeuvre that gives a mono-landmark localiser its first fixes. Without a pose the robot
// can plan nothing, and standing still it can fix nothing: Theorem 1 needs u sin(alpha) != 0
// (docs/localisation.md). So until its estimate has settled the robot turns in place until the
// landmark is abeam (alpha = +-pi/2, where the line of sight turns fastest, phi' = u / rho),
// then drives slowly keeping it there: a circle about the landmark, along which every signal
// the differentiators see is nearly constant, the case they are exact for. It needs only the
// bearing and whether the way ahead is clear (from the range scan, in the robot's frame).
#include <span>

#include "robocoop/behaviours/limits.hpp"
#include "robocoop/behaviours/pose.hpp"

namespace robocoop::behaviours {

struct LandmarkSeekParams {
  double speed = 0.2;      // m/s, while seeking (at most the robot's v_max)
  double turn_gain = 1.5;  // 1/s, from the bearing's offset from abeam to the turn rate
  double aligned = 0.15;   // rad: further from abeam, turn in place first
  double clearance = 0.4;  // m beyond the robot's radius that must be free ahead to drive
  double ahead = 1.0;      // rad, half-width of the sector "ahead"
  // A car cannot turn in place: it drives at `speed` from the start and steers (within its
  // curvature bound, which the robot's actuation applies) to bring the landmark abeam.
  bool turns_in_place = true;
};

// Whether a scan (beam k at angle_min + k increment, robot frame) has a return closer than
// `distance` within `half_width` of straight ahead.
bool blocked_ahead(std::span<const double> ranges, double angle_min, double increment,
                   double distance, double half_width);

class LandmarkSeek {
 public:
  explicit LandmarkSeek(const LandmarkSeekParams& params) : params_(params) {}

  // The command for this period: `bearing` is the landmark's direction in the robot's frame,
  // `blocked` whether the way ahead is obstructed (then the robot turns to circle the other way).
  Twist command(double bearing, bool blocked, const MotionLimits& limits);

  int side() const { return side_; }  // +1: landmark kept on the left, -1: on the right

 private:
  LandmarkSeekParams params_;
  // A blocked car backs away for this many commands (one per control period: 2 s at 50 Hz).
  static constexpr int kReverseCommands = 100;
  int side_ = 0;  // chosen at the first command: the nearer abeam direction
  int reversing_ = 0;
  bool turning_ = true;
};

}  // namespace robocoop::behaviours

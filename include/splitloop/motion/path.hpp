#pragma once
// A timed path: waypoints (q, q' per joint) each to be reached at its time,
// as a ROS 2 JointTrajectory gives them (docs/motion.md, "ROS 2"). The
// reference goes from waypoint to waypoint by the motion generator (plan()
// with the time left as its minimum duration: jerk-limited, arriving at each
// waypoint with zero acceleration), so a path is followed segment by segment
// inside the 1 kHz loop with one plan() per waypoint.
//
// Fixed capacity, no allocation: a path is built where allocation is allowed
// (the DDS bridge's thread), checked there, and copied into the loop.

#include <array>
#include <string>

#include "splitloop/core/types.hpp"
#include "splitloop/motion/otg.hpp"

namespace splitloop::motion {

class TimedPath {
 public:
  static constexpr int kCapacity = 256;  // waypoints; a longer path is refused
  struct Point {
    double t = 0;                        // since the path's start [s]
    std::array<double, kMaxJoints> q{};  // position [rad or m]
    std::array<double, kMaxJoints> v{};  // velocity at it
  };

  /// Empty, for n joints.
  void reset(int n) noexcept {
    n_ = n;
    count_ = 0;
  }
  /// Appends a point; false when full.
  bool append(const Point& p) noexcept {
    if (count_ >= kCapacity) return false;
    points_[static_cast<std::size_t>(count_++)] = p;
    return true;
  }
  /// Copies `other`'s points only (not the whole capacity).
  void assign(const TimedPath& other) noexcept;

  int joints() const noexcept { return n_; }
  int size() const noexcept { return count_; }
  const Point& point(int k) const noexcept { return points_[static_cast<std::size_t>(k)]; }
  Point& point(int k) noexcept { return points_[static_cast<std::size_t>(k)]; }
  /// Point k as a plan() target (q, q'; size joints()).
  void target(int k, Target& out) const noexcept;

 private:
  int n_ = 0, count_ = 0;
  std::array<Point, kCapacity> points_{};
};

/// Velocities for a path given by positions only: the last point at rest,
/// the first at rest, and each point between on the slopes of its two
/// segments: zero where they differ in sign (a turn), else their harmonic
/// mean (never beyond the smaller, so the motion does not overshoot), below
/// 0.99 of the velocity limit.
void fill_velocities(TimedPath& path, const Vec& v_max) noexcept;

/// Checks that every segment from point k to k + 1 (starting at rest in
/// acceleration at point k) can be made within `limits` in the time between
/// the two points, and stays within [lower, upper] on its way; and that
/// every point is inside [lower, upper] and its velocity within the limit.
/// The first segment, from wherever the reference is when the path is
/// taken, is the loop's to check. Empty string when the path is fine, else
/// what is wrong, naming the point (from 1) and the joint (from 1).
std::string check_path(const TimedPath& path, const Limits& limits, const Vec& lower,
                       const Vec& upper);

}  // namespace splitloop::motion

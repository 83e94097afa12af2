#pragma once
// A reference through waypoints (`reference.type: trajectory`,
// docs/scenarios.md): per joint, arcs of constant jerk, so that q_d is
// continuous with its velocity and acceleration and q_d''' is bounded (the
// SOSM's feed-forward needs it; docs/controller.md).
//
//   with times:    the C2 cubic spline through every waypoint at its time,
//                  at rest (q' = q'' = 0) at the first and the last: one
//                  extra free knot in the first and in the last segment gives
//                  the two extra conditions. Two equal waypoints in a row of
//                  a joint are a hold: the joint rests between them, and its
//                  spline on either side is at rest there as at the ends (a
//                  spline through them would overshoot the held position).
//                  Refused, naming the segment, when it would need more than
//                  the limits.
//   without times: the time-optimal motion (splitloop::motion) from each
//                  waypoint to the next, at rest at each, under the limits.
//
// Before the first waypoint's time the reference holds it; after the last,
// it holds the last. Sampling is noexcept and allocation-free (a binary
// search per joint).

#include <string>
#include <vector>

#include "splitloop/core/types.hpp"

namespace splitloop::control {

struct ReferenceSample;

struct WaypointLimits {
  Vec velocity, acceleration, jerk;  // > 0 per joint [rad or m, per s^k]
};

class JerkTable {
 public:
  JerkTable() = default;
  /// The spline through `waypoints` (row-major, count x n) at `times`
  /// (strictly increasing, count >= 2). Throws splitloop::Error naming
  /// `source` and the segment when a limit would be exceeded.
  static JerkTable spline(const std::vector<double>& waypoints, const std::vector<double>& times,
                          int n, const WaypointLimits& limits, const std::string& source);
  /// Time-optimal rest-to-rest motions from waypoint to waypoint (count >= 1).
  static JerkTable rest_to_rest(const std::vector<double>& waypoints, int n,
                                const WaypointLimits& limits, const std::string& source);

  int size() const noexcept { return n_; }
  double start() const noexcept { return t0_; }
  double end() const noexcept;
  /// q_d and its three derivatives at t [s] (resizes `out` to n, within capacity).
  void sample(double t, ReferenceSample& out) const noexcept;

 private:
  struct Joint {
    std::vector<double> t_end, jerk;  // per arc: end time [s], constant jerk
    std::vector<double> q, v, a;      // the state at each arc's start (and one past the last)
    void append(double duration, double jerk);
  };
  /// Refuses, naming the segment, a spline joint beyond a limit; `times`
  /// are its piece's waypoint times, the first being waypoint `first` + 1.
  static void check_segment_limits(const Joint& jt, int i, const std::vector<double>& times,
                                   const std::vector<double>& knots, const WaypointLimits& lim,
                                   const std::string& source, int first);
  /// Joint i's rest-to-rest spline through q at times (waypoints first ..),
  /// appended to jt.
  static void append_spline(Joint& jt, int i, const std::vector<double>& q,
                            const std::vector<double>& times, int first, const WaypointLimits& lim,
                            const std::string& source);
  int n_ = 0;
  double t0_ = 0.0;
  std::vector<Joint> joints_;
};

}  // namespace splitloop::control

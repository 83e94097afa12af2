#pragma once
// The RC's model guard (docs/safety.md, "The model guard"): in the split
// placement, whether the held model term n^ still describes the arm well
// enough for the gains, judged by how far the arm has moved since the
// sample that term answers, not by the term's age. Real time: record() and
// check() are noexcept and allocation-free; the ring of sent samples is
// allocated once, as long as the hard age limit.

#include <cstdint>
#include <vector>

#include "splitloop/control/held_term_bound.hpp"
#include "splitloop/core/time.hpp"
#include "splitloop/core/types.hpp"

namespace splitloop::node {

class ModelGuard {
 public:
  ModelGuard() = default;
  /// `bound` from tuning::model_guard_bound; `horizon`: how far back a
  /// held term's sample is looked up (the hard age limit) at `period`.
  ModelGuard(const control::HeldTermBound& bound, TimeNs horizon, TimeNs period);
  bool active() const noexcept { return !times_.empty(); }

  /// A sample the RC sent: its time and the state in it.
  void record(TimeNs t, const Vec& q, const Vec& v) noexcept;
  /// Forget every sample (a new session numbers and times them afresh).
  void clear() noexcept;

  /// The verdict on a held term answering the sample of time `t_sample`, at
  /// the arm's state q, v: within the bound, or the joint whose load is
  /// furthest beyond it (`value` its load over its budget, > 1), or, if
  /// that sample is no longer known, joint -1.
  struct Verdict {
    bool within = true;
    int joint = -1;    // 0-based
    double value = 0;  // the worst joint's load / budget
  };
  Verdict check(TimeNs t_sample, const Vec& q, const Vec& v) noexcept;

 private:
  bool find(TimeNs t_sample) noexcept;  // into q_s_, v_s_
  control::HeldTermBound bound_;
  std::vector<TimeNs> times_;  // ring, -1: empty
  Eigen::MatrixXd qs_, vs_;    // ring columns (n x slots: past Vec's fixed capacity)
  std::size_t next_ = 0;
  TimeNs held_t_ = -1;  // the held term's sample, found
  bool held_known_ = false;
  Vec q_s_, v_s_, dq_, dv_, scratch_, load_;
};

}  // namespace splitloop::node

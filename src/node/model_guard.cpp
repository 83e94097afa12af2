#include "splitloop/node/model_guard.hpp"

#include <algorithm>
#include <cmath>

#include "splitloop/core/error.hpp"

namespace splitloop::node {

ModelGuard::ModelGuard(const control::HeldTermBound& bound, TimeNs horizon, TimeNs period)
    : bound_(bound) {
  const int n = static_cast<int>(bound.budget.size());
  if (n == 0 || bound.k_q.rows() != n || bound.k_q.cols() != n || bound.k_v.rows() != n ||
      bound.k_v.cols() != n || bound.load.rows() != n || bound.load.cols() != n ||
      bound.rate.size() != n)
    throw Error(expected_found("the model guard's bound", cat(n, " joints throughout"),
                               "matrices of another size"));
  if (!(bound.budget.array() > 0.0).all())
    throw Error(expected_found("the model guard's budget", "> 0 on every joint",
                               cat("the least ", bound.budget.minCoeff())));
  if (period <= 0 || horizon <= 0)
    throw Error(expected_found("the model guard's horizon and period", "> 0", "not"));
  const auto slots = static_cast<std::size_t>(horizon / period) + 2;
  times_.assign(slots, -1);
  qs_ = Eigen::MatrixXd::Zero(n, static_cast<Eigen::Index>(slots));
  vs_ = Eigen::MatrixXd::Zero(n, static_cast<Eigen::Index>(slots));
  for (Vec* v : {&q_s_, &v_s_, &dq_, &dv_, &scratch_, &load_}) *v = Vec::Zero(n);
}

void ModelGuard::record(TimeNs t, const Vec& q, const Vec& v) noexcept {
  if (times_.empty()) return;
  const auto k = static_cast<Eigen::Index>(next_);
  times_[next_] = t;
  qs_.col(k) = q;
  vs_.col(k) = v;
  next_ = (next_ + 1) % times_.size();
}

void ModelGuard::clear() noexcept {
  std::fill(times_.begin(), times_.end(), TimeNs{-1});
  next_ = 0;
  held_t_ = -1;
  held_known_ = false;
}

bool ModelGuard::find(TimeNs t_sample) noexcept {
  // the ring holds increasing times from next_ on: a binary search over it
  const std::size_t size = times_.size();
  std::size_t lo = 0, hi = size;
  while (lo < hi) {
    const std::size_t mid = lo + (hi - lo) / 2;
    const TimeNs t = times_[(next_ + mid) % size];
    if (t < t_sample)  // -1 (empty) sorts first, as the oldest
      lo = mid + 1;
    else
      hi = mid;
  }
  if (lo == size) return false;
  const std::size_t at = (next_ + lo) % size;
  if (times_[at] != t_sample) return false;
  q_s_ = qs_.col(static_cast<Eigen::Index>(at));
  v_s_ = vs_.col(static_cast<Eigen::Index>(at));
  return true;
}

ModelGuard::Verdict ModelGuard::check(TimeNs t_sample, const Vec& q, const Vec& v) noexcept {
  Verdict out;
  if (times_.empty()) return out;
  if (t_sample != held_t_) {  // a new held term: its sample, looked up once
    held_t_ = t_sample;
    held_known_ = find(t_sample);
  }
  if (!held_known_) {
    out.within = false;
    return out;
  }
  dq_ = (q - q_s_).cwiseAbs();
  dv_ = (v - v_s_).cwiseAbs();
  bound_.load_of(dq_, dv_, scratch_, load_);
  for (int i = 0; i < load_.size(); ++i) {
    const double ratio = load_[i] / bound_.budget[i];
    if (!(ratio <= 1.0) && (out.within || ratio > out.value)) {
      out = {false, i, ratio};
    }
  }
  return out;
}

}  // namespace splitloop::node

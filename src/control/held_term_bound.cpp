#include "splitloop/control/held_term_bound.hpp"

namespace splitloop::control {

void HeldTermBound::load_of(const Vec& dq, const Vec& dv, Vec& scratch, Vec& out) const noexcept {
  scratch.noalias() = k_q * dq;
  scratch.noalias() += k_v * dv;
  scratch *= beta;
  scratch += rate;
  out.noalias() = load * scratch;
}

}  // namespace splitloop::control

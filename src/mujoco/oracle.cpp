#include "splitloop/mujoco/oracle.hpp"

#include "load.hpp"

namespace splitloop::mujoco {

Oracle::Oracle(const std::string& path) {
  model_ = load_model(path, "", "'" + path + "'");
  model_->opt.disableflags |= mjDSBL_CONSTRAINT;
  data_ = mj_makeData(model_);
}

Oracle::~Oracle() {
  mj_deleteData(data_);
  mj_deleteModel(model_);
}

int Oracle::nv() const noexcept { return model_->nv; }

void Oracle::set_state(const Vec& q, const Vec& v, const Vec& a) {
  for (int i = 0; i < model_->nv; ++i) {
    data_->qpos[i] = q[i];
    data_->qvel[i] = v[i];
    data_->qacc[i] = a[i];
  }
}

Vec Oracle::inverse_dynamics(const Vec& q, const Vec& v, const Vec& a) {
  set_state(q, v, a);
  mj_kinematics(model_, data_);
  mj_comPos(model_, data_);
  mj_comVel(model_, data_);
  Vec out(model_->nv);
  mj_rne(model_, data_, 1, out.data());
  return out;
}

Mat Oracle::mass_matrix(const Vec& q) {
  set_state(q, Vec::Zero(model_->nv), Vec::Zero(model_->nv));
  mj_kinematics(model_, data_);
  mj_comPos(model_, data_);
  mj_crb(model_, data_);
  mjtNum full[kMaxJoints * kMaxJoints];
  mj_fullM(model_, full, data_->qM);
  const int n = model_->nv;
  Mat out(n, n);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) out(r, c) = full[r * n + c];
  return out;
}

}  // namespace splitloop::mujoco

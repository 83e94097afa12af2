#include "mujoco/mujoco_peer.hpp"

#include <stdexcept>

namespace splitloop::peers {

MujocoPeer::MujocoPeer(const std::string& path) {
  char error[1024] = {0};
  model_ = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  if (model_ == nullptr) throw std::runtime_error("MuJoCo could not load '" + path + "': " + error);
  model_->opt.disableflags |= mjDSBL_CONSTRAINT;
  data_ = mj_makeData(model_);
}

MujocoPeer::~MujocoPeer() {
  mj_deleteData(data_);
  mj_deleteModel(model_);
}

void MujocoPeer::set_state(const Vec& q, const Vec& v, const Vec& a) {
  for (int i = 0; i < model_->nv; ++i) {
    data_->qpos[i] = q[i];
    data_->qvel[i] = v[i];
    data_->qacc[i] = a[i];
  }
}

Vec MujocoPeer::inverse_dynamics(const Vec& q, const Vec& v, const Vec& a) {
  set_state(q, v, a);
  mj_kinematics(model_, data_);
  mj_comPos(model_, data_);
  mj_comVel(model_, data_);
  Vec out(model_->nv);
  mj_rne(model_, data_, 1, out.data());
  return out;
}

Mat MujocoPeer::mass_matrix(const Vec& q) {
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

}  // namespace splitloop::peers

#include "splitloop/mujoco/mujoco_physics.hpp"

#include <mujoco/mujoco.h>

#include <cmath>
#include <cstring>
#include <mutex>

#include "load.hpp"
#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/urdf.hpp"

namespace splitloop::mujoco {
namespace {

class MujocoPhysics final : public plant::ExternalPhysics {
 public:
  MujocoPhysics(mjModel* model, mjData* data) : m_(model), d_(data) {}
  ~MujocoPhysics() override {
    mj_deleteData(d_);
    mj_deleteModel(m_);
  }
  MujocoPhysics(const MujocoPhysics&) = delete;
  MujocoPhysics& operator=(const MujocoPhysics&) = delete;

  std::string_view name() const noexcept override { return "mujoco"; }

  void set_state(const Vec& q, const Vec& v) noexcept override {
    mj_resetData(m_, d_);
    for (int i = 0; i < m_->nv; ++i) {
      d_->qpos[i] = q[i];
      d_->qvel[i] = v[i];
    }
    mj_forward(m_, d_);
  }

  bool step(double h, const Vec& tau, Vec& q, Vec& v) noexcept override {
    const int n = m_->nv;
    for (int i = 0; i < n; ++i) d_->qfrc_applied[i] = tau[i];
    m_->opt.timestep = h;  // the last step of a span may be shorter
    mj_step(m_, d_);
    bool finite = true;
    for (int i = 0; i < n; ++i)
      finite = finite && std::isfinite(d_->qpos[i]) && std::isfinite(d_->qvel[i]);
    // MuJoCo resets a state whose acceleration is bad and counts a warning
    const int bad = d_->warning[mjWARN_BADQACC].number;
    if (!finite || bad != bad_qacc_) {
      bad_qacc_ = bad;
      set_state(q, v);  // back to the last good state
      return false;
    }
    for (int i = 0; i < n; ++i) {
      q[i] = d_->qpos[i];
      v[i] = d_->qvel[i];
    }
    return true;
  }

 private:
  mjModel* m_;
  mjData* d_;
  int bad_qacc_ = 0;
};

}  // namespace

mjModel* load_model(const std::string& path, const std::string& text, const std::string& what) {
  static std::mutex load_mutex;
  const std::lock_guard<std::mutex> lock(load_mutex);
  char error[1000] = {0};
  mjModel* model = nullptr;
  if (text.empty()) {
    model = mj_loadXML(path.c_str(), nullptr, error, sizeof error);
  } else {
    mjVFS vfs;
    mj_defaultVFS(&vfs);
    if (mj_makeEmptyFileVFS(&vfs, path.c_str(), static_cast<int>(text.size())) != 0)
      throw Error(cat("MuJoCo: could not make its in-memory file for ", what));
    const int at = mj_findFileVFS(&vfs, path.c_str());
    std::memcpy(vfs.filedata[at], text.data(), text.size());
    model = mj_loadXML(path.c_str(), &vfs, error, sizeof error);
    mj_deleteVFS(&vfs);
  }
  if (!model) throw Error(cat("MuJoCo refused ", what, ": ", error));
  return model;
}

std::unique_ptr<plant::ExternalPhysics> make_physics(const dynamics::ModelSpec& spec,
                                                     plant::Integrator integrator, bool end_stops) {
  mjModel* model =
      load_model("plant.urdf", dynamics::to_urdf(spec), cat("the true plant '", spec.name, "'"));
  const auto refuse = [&](const std::string& what) {
    mj_deleteModel(model);
    throw Error(cat("MuJoCo's copy of '", spec.name, "': ", what));
  };
  if (model->nv != static_cast<int>(spec.joints.size()) || model->nq != model->nv)
    refuse(expected_found("degrees of freedom", cat(spec.joints.size()), cat(model->nv)));
  for (int i = 0; i < model->nv; ++i) {
    const char* name = mj_id2name(model, mjOBJ_JOINT, i);
    const std::string& want = spec.joints[static_cast<std::size_t>(i)].name;
    if (!name || want != name)
      refuse(expected_found(cat("joint ", i + 1), cat("'", want, "'"),
                            cat("'", name ? name : "", "'")));
  }
  model->opt.disableflags |= mjDSBL_CONTACT;
  // the limits as stops, or not at all (whatever the URDF import chose)
  for (int i = 0; i < model->njnt; ++i) {
    const dynamics::JointLimits& l = spec.joints[static_cast<std::size_t>(i)].limits;
    const bool bounded = std::isfinite(l.lower) && std::isfinite(l.upper);
    model->jnt_limited[i] = end_stops && bounded ? 1 : 0;
    if (bounded) {
      model->jnt_range[2 * i] = l.lower;
      model->jnt_range[2 * i + 1] = l.upper;
    }
  }
  model->opt.integrator = integrator == plant::Integrator::kRk4 ? mjINT_RK4 : mjINT_EULER;
  for (int k = 0; k < 3; ++k) model->opt.gravity[k] = spec.gravity[k];
  mjData* data = mj_makeData(model);
  if (!data) refuse("mj_makeData failed");
  return std::make_unique<MujocoPhysics>(model, data);
}

}  // namespace splitloop::mujoco

// `splitloop model FILE`: prints a robot model and its dynamics at a state,
// so a user can inspect a robot and compare splitloop with any other engine.

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "joint_args.hpp"
#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/algorithms.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "warnings.hpp"

namespace splitloop::app {
namespace {

/// One of --q/--v/--a: the values in SI (none given: zero).
Vec state_vector(const std::vector<std::string>& values, const char* flag, bool degrees,
                 const dynamics::Model& model, dynamics::Dim dim) {
  if (values.empty()) return Vec::Zero(model.nv());
  std::vector<std::string> names;
  for (int i = 0; i < model.nv(); ++i) names.push_back(model.joint(i).name);
  return joint_arguments(values, dynamics::joint_types(model), dim, degrees, flag, names,
                         cat(" of '", model.name(), "'"));
}

nlohmann::json to_json(const Vec& v) {
  nlohmann::json j = nlohmann::json::array();
  for (int i = 0; i < v.size(); ++i) j.push_back(v[i]);
  return j;
}

nlohmann::json to_json(const Mat& m) {
  nlohmann::json j = nlohmann::json::array();
  for (int r = 0; r < m.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    j.push_back(row);
  }
  return j;
}

/// Infinite limits ("none") become JSON null.
nlohmann::json limit_json(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

void print_vector(std::ostream& os, const char* label, const Vec& v) {
  os << std::setw(30) << std::left << label << std::right;
  for (int i = 0; i < v.size(); ++i) os << std::setw(15) << v[i];
  os << "\n";
}

/// Per joint, SI to the display unit (deg, mm).
Vec display_scales(const std::vector<dynamics::JointType>& types) {
  Vec s(static_cast<int>(types.size()));
  for (std::size_t i = 0; i < types.size(); ++i)
    s[static_cast<int>(i)] = dynamics::display_unit(types[i], dynamics::Dim::kPosition).per_si;
  return s;
}

std::string limit_text(double x, double scale) {
  if (!std::isfinite(x)) return "-";
  std::ostringstream os;
  os << std::setprecision(5) << x * scale;
  return os.str();
}

}  // namespace

int run_model(const ModelArgs& args) {
  std::vector<std::string> warnings;
  const dynamics::Model model = dynamics::load_urdf(args.file, &warnings);
  report_warnings(warnings);
  const int n = model.nv();
  const Vec q = state_vector(args.q, "--q", args.degrees, model, dynamics::Dim::kPosition);
  const Vec v = state_vector(args.v, "--v", args.degrees, model, dynamics::Dim::kVelocity);
  const Vec a = state_vector(args.a, "--a", args.degrees, model, dynamics::Dim::kAcceleration);

  dynamics::Data data(model);
  const Mat B = dynamics::crba(model, data, q);
  const Vec g = dynamics::gravity(model, data, q);
  const Vec nb = dynamics::bias(model, data, q, v);
  const Vec tau = dynamics::rnea(model, data, q, v, a);
  const Vec fr = dynamics::friction_torque(model, data, v);
  const Vec u = tau + fr;

  if (args.json) {
    nlohmann::json j;
    j["model"] = {{"name", model.name()},
                  {"file", args.file},
                  {"base_link", model.spec().base_link},
                  {"joints", n},
                  {"moving_mass_kg", model.total_mass()},
                  {"gravity", {model.gravity().x(), model.gravity().y(), model.gravity().z()}}};
    nlohmann::json joints = nlohmann::json::array();
    for (int i = 0; i < n; ++i) {
      const dynamics::JointSpec& js = model.joint(i);
      joints.push_back(
          {{"name", js.name},
           {"link", js.link},
           {"type", js.type == dynamics::JointType::kRevolute ? "revolute" : "prismatic"},
           {"axis", {js.axis.x(), js.axis.y(), js.axis.z()}},
           {"lower", limit_json(js.limits.lower)},
           {"upper", limit_json(js.limits.upper)},
           {"velocity_limit", limit_json(js.limits.velocity)},
           {"effort_limit", limit_json(js.limits.effort)},
           {"viscous_friction", js.friction.viscous},
           {"coulomb_friction", js.friction.coulomb},
           {"body_mass_kg", js.inertial.mass}});
    }
    j["model"]["joint_list"] = joints;
    j["state"] = {
        {"q", to_json(q)}, {"v", to_json(v)}, {"a", to_json(a)}, {"units", "SI (rad, m)"}};
    j["B"] = to_json(B);
    j["g"] = to_json(g);
    j["n"] = to_json(nb);
    j["friction"] = to_json(fr);
    j["tau"] = to_json(tau);
    j["u"] = to_json(u);
    std::cout << std::setprecision(17) << j.dump(2) << "\n";
    return 0;
  }

  std::cout << "model '" << model.name() << "' from " << args.file << ": " << n << " joints, base '"
            << model.spec().base_link << "', moving mass " << model.total_mass() << " kg, gravity ("
            << model.gravity().transpose() << ") m/s^2\n\n";
  std::cout << std::left << std::setw(4) << "#" << std::setw(16) << "joint" << std::setw(11)
            << "type" << std::setw(22) << "axis" << std::right << std::setw(11) << "lower"
            << std::setw(11) << "upper" << std::setw(10) << "vel" << std::setw(10) << "effort"
            << std::setw(10) << "Fv" << std::setw(10) << "Fd" << std::setw(10) << "mass"
            << "\n";
  for (int i = 0; i < n; ++i) {
    const dynamics::JointSpec& js = model.joint(i);
    const bool rev = js.type == dynamics::JointType::kRevolute;
    const double scale = dynamics::display_unit(js.type, dynamics::Dim::kPosition).per_si;
    std::ostringstream axis;
    axis << std::setprecision(3) << "(" << js.axis.x() << " " << js.axis.y() << " " << js.axis.z()
         << ")";
    std::cout << std::left << std::setw(4) << i << std::setw(16) << js.name << std::setw(11)
              << (rev ? "revolute" : "prismatic") << std::setw(22) << axis.str() << std::right
              << std::setw(11) << limit_text(js.limits.lower, scale) << std::setw(11)
              << limit_text(js.limits.upper, scale) << std::setw(10)
              << limit_text(js.limits.velocity, 1.0) << std::setw(10)
              << limit_text(js.limits.effort, 1.0) << std::setw(10) << js.friction.viscous
              << std::setw(10) << js.friction.coulomb << std::setw(10) << js.inertial.mass << "\n";
  }
  std::cout << "units: limits in deg (revolute) or mm (prismatic), vel in rad/s or m/s, effort in\n"
               "       N m or N, Fv viscous [N m s/rad or N s/m], Fd Coulomb [N m or N], mass of\n"
               "       the moving body [kg]\n\n";
  // the state in SI, each joint in its own unit
  const std::vector<dynamics::JointType> types = dynamics::joint_types(model);
  const auto unit = [&](const char* what, dynamics::Dim d) {
    std::vector<std::string> units;
    for (const dynamics::JointType t : types)
      if (std::find(units.begin(), units.end(), dynamics::si_unit(t, d).name) == units.end())
        units.emplace_back(dynamics::si_unit(t, d).name);
    return cat(what, " [", units.front(), units.size() > 1 ? " or " + units.back() : "", "]");
  };
  std::cout << std::setprecision(8);
  print_vector(std::cout, unit("q", dynamics::Dim::kPosition).c_str(), q);
  print_vector(std::cout, unit("v", dynamics::Dim::kVelocity).c_str(), v);
  print_vector(std::cout, unit("a", dynamics::Dim::kAcceleration).c_str(), a);
  if (args.degrees)
    print_vector(
        std::cout,
        cat("q [",
            dynamics::mixed_kinds(types) ? "deg or mm" : dynamics::display_name(types.front()), "]")
            .c_str(),
        q.cwiseProduct(display_scales(types)));
  const bool any_prismatic =
      dynamics::mixed_kinds(types) || types.front() == dynamics::JointType::kPrismatic;
  std::cout << (any_prismatic ? "\nB(q) [kg m^2, kg m or kg]\n" : "\nB(q) [kg m^2]\n");
  for (int r = 0; r < n; ++r) {
    std::cout << std::setw(30) << "";
    for (int c = 0; c < n; ++c) std::cout << std::setw(15) << B(r, c);
    std::cout << "\n";
  }
  std::cout << "\n";
  print_vector(std::cout, unit("g(q)", dynamics::Dim::kEffort).c_str(), g);
  print_vector(std::cout, unit("n(q,v) = C v + g", dynamics::Dim::kEffort).c_str(), nb);
  print_vector(std::cout, unit("tau = B a + n", dynamics::Dim::kEffort).c_str(), tau);
  print_vector(std::cout, unit("friction(v)", dynamics::Dim::kEffort).c_str(), fr);
  print_vector(std::cout, unit("u = tau + friction", dynamics::Dim::kEffort).c_str(), u);
  return 0;
}

}  // namespace splitloop::app

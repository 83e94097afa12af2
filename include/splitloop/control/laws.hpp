#pragma once
// Outer-loop laws: each turns the tracking error into the acceleration
// command y that inverse dynamics (u = B^ y + n^) makes the arm follow, so
// every law runs in every placement.
//
// Per joint i: x1 = q_d - q, x2 = q_d' - q', s = x2 + beta x1 (paper eq. 4-5).
//
// - SosmLaw: the paper's sub-optimal second-order sliding mode (eq. 6-10,
//   Bartolini-Ferrara-Usai), y integrated from w (eq. 7) in difference form:
//     y_k = y_(k-1) + dt w_k + (q_d''_k - q_d''_(k-1)) + beta (q_d'_k - q_d'_(k-1))
//   and, in the compensated form (the default; docs/design.md, the SOSM's
//   integration), - dt beta y_(k-1), which cancels the known -beta y inside
//   eq. 8's uncertainty: s'' = eta' + beta eta - w.
// - PdLaw: computed-torque PD, y = q_d'' + kd x2 + kp x1.
// - SmcLaw: first-order sliding mode, y = q_d'' + beta x2 + k sgn(s), with
//   sgn the sign or, with a boundary layer phi > 0, sat(s / phi).
// - SuperTwistingLaw: y = q_d'' + beta x2 + k1 |s|^(1/2) sgn(s) + z,
//   z' = k2 sgn(s).
//
// configure() validates and sizes (not real time); reset() starts the law at
// its first sample; update() is real time: noexcept, allocation-free.

#include <array>
#include <memory>
#include <string>
#include <string_view>

#include "splitloop/control/reference.hpp"
#include "splitloop/core/names.hpp"
#include "splitloop/core/status.hpp"
#include "splitloop/core/types.hpp"

namespace splitloop::control {

/// Tracking error of one sample: x1 = q_d - q [rad], x2 = q_d' - q' [rad/s].
struct TrackingError {
  Vec x1, x2;
};

class AccelerationLaw {
 public:
  virtual ~AccelerationLaw() = default;
  virtual std::string_view name() const noexcept = 0;
  /// Sizes for n joints at control period dt [s]; validates gains. Throws splitloop::Error.
  virtual void configure(int n, double dt) = 0;
  /// Starts at the first sample: y becomes q_d''(0), integrators restart.
  virtual void reset(const TrackingError& e, const ReferenceSample& r) noexcept = 0;
  /// One control period: y [rad/s^2], size n.
  virtual Status update(const TrackingError& e, const ReferenceSample& r, Vec& y) noexcept = 0;
  /// The sliding variable s of the last update (zeros for laws without one).
  const Vec& sliding() const noexcept { return s_; }

 protected:
  Vec s_;
};

enum class SosmForm : std::uint8_t { kPaper, kCompensated };
inline constexpr Names<SosmForm, 2> kSosmFormNames{
    {{SosmForm::kCompensated, "compensated"}, {SosmForm::kPaper, "paper"}}};

struct SosmSpec {
  double beta = 10.0;       // sliding-surface slope [1/s]
  double alpha_star = 0.9;  // Table 1
  Vec w_max;                // W_max per joint [rad/s^3] (Table 1: 230, 1330, 10220)
  SosmForm form = SosmForm::kCompensated;
  double hysteresis = 0.0;  // extremum-detection band on s [rad/s]; 0 = Figure 4 as published
};

/// Sub-optimal SOSM. Exposes its per-joint internals for tests and logs.
class SosmLaw final : public AccelerationLaw {
 public:
  explicit SosmLaw(SosmSpec spec) : spec_(std::move(spec)) {}
  std::string_view name() const noexcept override;
  void configure(int n, double dt) override;
  void reset(const TrackingError& e, const ReferenceSample& r) noexcept override;
  Status update(const TrackingError& e, const ReferenceSample& r, Vec& y) noexcept override;

  const SosmSpec& spec() const noexcept { return spec_; }
  const Vec& xi_max() const noexcept { return xi_max_; }  // last extremal value of s
  const Vec& w() const noexcept { return w_; }            // auxiliary control
  const Vec& alpha() const noexcept { return alpha_; }    // alpha* or 1
  const Vec& y() const noexcept { return y_; }

 private:
  void detect_extremum(int i, double s) noexcept;

  SosmSpec spec_;
  int n_ = 0;
  double dt_ = 0.0;
  Vec y_, xi_max_, w_, alpha_, prev_s_, prev_a_, prev_v_, peak_, trough_;
  std::array<bool, kMaxJoints> rising_{};
};

struct PdSpec {
  Vec kp;  // [1/s^2]
  Vec kd;  // [1/s]
};

class PdLaw final : public AccelerationLaw {
 public:
  explicit PdLaw(PdSpec spec) : spec_(std::move(spec)) {}
  std::string_view name() const noexcept override;
  void configure(int n, double dt) override;
  void reset(const TrackingError&, const ReferenceSample&) noexcept override {}
  Status update(const TrackingError& e, const ReferenceSample& r, Vec& y) noexcept override;

 private:
  PdSpec spec_;
  int n_ = 0;
};

struct SmcSpec {
  double beta = 10.0;           // [1/s]
  Vec k;                        // switching gain per joint [rad/s^2]
  double boundary_layer = 0.0;  // phi [rad/s]; 0 = pure sign
};

class SmcLaw final : public AccelerationLaw {
 public:
  explicit SmcLaw(SmcSpec spec) : spec_(std::move(spec)) {}
  std::string_view name() const noexcept override;
  void configure(int n, double dt) override;
  void reset(const TrackingError&, const ReferenceSample&) noexcept override {}
  Status update(const TrackingError& e, const ReferenceSample& r, Vec& y) noexcept override;

 private:
  SmcSpec spec_;
  int n_ = 0;
};

struct SuperTwistingSpec {
  double beta = 10.0;  // [1/s]
  Vec k1;              // [rad^(1/2) / s^(3/2)]
  Vec k2;              // [rad/s^3]
  /// The default gains for a bound W on |s''| (the SOSM's W_max):
  /// k1 = 1.5 sqrt(W), k2 = 1.1 W, Levant's classic choice; empty without W.
  static SuperTwistingSpec from_w_max(double beta, const Vec& w_max);
};

class SuperTwistingLaw final : public AccelerationLaw {
 public:
  explicit SuperTwistingLaw(SuperTwistingSpec spec) : spec_(std::move(spec)) {}
  std::string_view name() const noexcept override;
  void configure(int n, double dt) override;
  void reset(const TrackingError& e, const ReferenceSample& r) noexcept override;
  Status update(const TrackingError& e, const ReferenceSample& r, Vec& y) noexcept override;

 private:
  SuperTwistingSpec spec_;
  int n_ = 0;
  double dt_ = 0.0;
  Vec z_;
};

/// Which law, with its parameters (one of the specs is used).
struct LawSpec {
  enum class Type : std::uint8_t { kSosm, kPd, kSmc, kSuperTwisting } type = Type::kSosm;
  SosmSpec sosm;
  PdSpec pd;
  SmcSpec smc;
  SuperTwistingSpec super_twisting;
};

/// The laws, one row each: a new law is its class and spec (above, or a
/// header of its own), its member of LawSpec, a row here, and its block's
/// reader in the scenario (docs/design.md, "Where to make a change").
struct LawInfo {
  LawSpec::Type type;
  std::string_view name;   // controller.law
  std::string_view block;  // its gains' block under controller ("": none of its own)
  bool needs_w_max;        // controller.w_max must be given (or Table 1's, on the paper's arm)
  std::unique_ptr<AccelerationLaw> (*make)(const LawSpec&);
};
std::unique_ptr<AccelerationLaw> make_sosm(const LawSpec& spec);
std::unique_ptr<AccelerationLaw> make_pd(const LawSpec& spec);
std::unique_ptr<AccelerationLaw> make_smc(const LawSpec& spec);
std::unique_ptr<AccelerationLaw> make_super_twisting(const LawSpec& spec);
inline constexpr std::array<LawInfo, 4> kLaws{{
    {LawSpec::Type::kSosm, "sosm", "", true, &make_sosm},
    {LawSpec::Type::kPd, "pd", "pd", false, &make_pd},
    {LawSpec::Type::kSmc, "smc", "smc", false, &make_smc},
    {LawSpec::Type::kSuperTwisting, "super_twisting", "super_twisting", true, &make_super_twisting},
}};
/// The law names as a name table (parsing, messages, summaries), from kLaws.
inline constexpr Names<LawSpec::Type, kLaws.size()> kLawNames = [] {
  Names<LawSpec::Type, kLaws.size()> t{};
  for (std::size_t i = 0; i < kLaws.size(); ++i) t[i] = {kLaws[i].type, kLaws[i].name};
  return t;
}();
/// The row of a law type (every type has one: a test checks).
const LawInfo& law_info(LawSpec::Type t);

std::unique_ptr<AccelerationLaw> make_law(const LawSpec& spec);
std::string to_string(LawSpec::Type t);
std::string to_string(SosmForm f);

}  // namespace splitloop::control

#include "splitloop/control/laws.hpp"

#include <cmath>

#include "splitloop/core/error.hpp"

namespace splitloop::control {
namespace {

double sgn(double x) noexcept { return (x > 0.0) - (x < 0.0); }

void check_gains(const Vec& g, int n, const char* name, bool allow_zero) {
  if (g.size() != n)
    throw Error(expected_found(name, cat(n, " values (one per joint)"), cat(g.size())));
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(g[i]) || g[i] < 0.0 || (!allow_zero && g[i] == 0.0))
      throw Error(expected_found(cat(name, "[", i, "]"), allow_zero ? "a finite value >= 0" : "> 0",
                                 cat(g[i])));
}

void check_beta(double beta, const char* name) {
  if (!(beta > 0.0) || !std::isfinite(beta))
    throw Error(expected_found(name, "> 0 [1/s]", cat(beta)));
}

void check_dt(double dt) {
  if (!(dt > 0.0)) throw Error(expected_found("control period", "> 0 [s]", cat(dt)));
}

}  // namespace

// ---------------------------------------------------------------- SOSM

void SosmLaw::configure(int n, double dt) {
  check_dt(dt);
  check_beta(spec_.beta, "sosm beta");
  if (!(spec_.alpha_star > 0.0 && spec_.alpha_star <= 1.0))
    throw Error(expected_found("sosm alpha_star", "a value in (0, 1]", cat(spec_.alpha_star)));
  check_gains(spec_.w_max, n, "sosm w_max", false);
  if (!(spec_.hysteresis >= 0.0) || !std::isfinite(spec_.hysteresis))
    throw Error(expected_found("sosm hysteresis", ">= 0 [rad/s]", cat(spec_.hysteresis)));
  n_ = n;
  dt_ = dt;
  for (Vec* v : {&y_, &xi_max_, &w_, &alpha_, &prev_s_, &prev_a_, &prev_v_, &peak_, &trough_, &s_})
    *v = Vec::Zero(n);
}

void SosmLaw::reset(const TrackingError& e, const ReferenceSample& r) noexcept {
  for (int i = 0; i < n_; ++i) {
    const double s = e.x2[i] + spec_.beta * e.x1[i];
    s_[i] = s;
    xi_max_[i] = s;  // Figure 4: xi1_max starts at xi1(0)
    rising_[i] = s > 0.0;
    peak_[i] = trough_[i] = s;
    prev_s_[i] = s;
    w_[i] = 0.0;
    alpha_[i] = 1.0;
  }
  y_ = r.a;
  prev_a_ = r.a;
  prev_v_ = r.v;
}

void SosmLaw::detect_extremum(int i, double s) noexcept {
  const double h = spec_.hysteresis;
  if (h == 0.0) {
    // Figure 4 as published: at sample k+1, s_k was an extremum if the
    // direction changed (one sample late).
    const double prev = prev_s_[i];
    if (rising_[i] && s < prev) {
      xi_max_[i] = prev;
      rising_[i] = false;
    }
    if (!rising_[i] && s > prev) {
      xi_max_[i] = prev;
      rising_[i] = true;
    }
    return;
  }
  // With a band h: an extremum counts only once s has come back by h from it.
  if (rising_[i]) {
    peak_[i] = std::max(peak_[i], s);
    if (s < peak_[i] - h) {
      xi_max_[i] = peak_[i];
      rising_[i] = false;
      trough_[i] = s;
    }
  } else {
    trough_[i] = std::min(trough_[i], s);
    if (s > trough_[i] + h) {
      xi_max_[i] = trough_[i];
      rising_[i] = true;
      peak_[i] = s;
    }
  }
}

Status SosmLaw::update(const TrackingError& e, const ReferenceSample& r, Vec& y) noexcept {
  const double beta = spec_.beta;
  for (int i = 0; i < n_; ++i) {
    const double s = e.x2[i] + beta * e.x1[i];
    detect_extremum(i, s);
    const double half = s - 0.5 * xi_max_[i];
    const double a = half * (xi_max_[i] - s) > 0.0 ? spec_.alpha_star : 1.0;
    const double w = a * spec_.w_max[i] * sgn(half);
    double dy = dt_ * w + (r.a[i] - prev_a_[i]) + beta * (r.v[i] - prev_v_[i]);
    if (spec_.form == SosmForm::kCompensated) dy -= dt_ * beta * y_[i];
    y_[i] += dy;
    s_[i] = s;
    w_[i] = w;
    alpha_[i] = a;
    prev_s_[i] = s;
  }
  prev_a_ = r.a;
  prev_v_ = r.v;
  y = y_;
  return all_finite(y) ? Status::kOk : Status::kNotFinite;
}

// ---------------------------------------------------------------- PD

void PdLaw::configure(int n, double dt) {
  check_dt(dt);
  check_gains(spec_.kp, n, "pd kp", true);
  check_gains(spec_.kd, n, "pd kd", true);
  n_ = n;
  s_ = Vec::Zero(n);
}

Status PdLaw::update(const TrackingError& e, const ReferenceSample& r, Vec& y) noexcept {
  y = r.a + spec_.kd.cwiseProduct(e.x2) + spec_.kp.cwiseProduct(e.x1);
  return all_finite(y) ? Status::kOk : Status::kNotFinite;
}

// ---------------------------------------------------------------- first-order SMC

void SmcLaw::configure(int n, double dt) {
  check_dt(dt);
  check_beta(spec_.beta, "smc beta");
  check_gains(spec_.k, n, "smc k", false);
  if (!(spec_.boundary_layer >= 0.0) || !std::isfinite(spec_.boundary_layer))
    throw Error(expected_found("smc boundary_layer", ">= 0 [rad/s]", cat(spec_.boundary_layer)));
  n_ = n;
  s_ = Vec::Zero(n);
}

Status SmcLaw::update(const TrackingError& e, const ReferenceSample& r, Vec& y) noexcept {
  y.resize(n_);
  const double phi = spec_.boundary_layer;
  for (int i = 0; i < n_; ++i) {
    const double s = e.x2[i] + spec_.beta * e.x1[i];
    const double sw = phi > 0.0 ? std::clamp(s / phi, -1.0, 1.0) : sgn(s);
    y[i] = r.a[i] + spec_.beta * e.x2[i] + spec_.k[i] * sw;
    s_[i] = s;
  }
  return all_finite(y) ? Status::kOk : Status::kNotFinite;
}

// ---------------------------------------------------------------- super-twisting

void SuperTwistingLaw::configure(int n, double dt) {
  check_dt(dt);
  check_beta(spec_.beta, "super_twisting beta");
  check_gains(spec_.k1, n, "super_twisting k1", false);
  check_gains(spec_.k2, n, "super_twisting k2", false);
  n_ = n;
  dt_ = dt;
  s_ = Vec::Zero(n);
  z_ = Vec::Zero(n);
}

void SuperTwistingLaw::reset(const TrackingError&, const ReferenceSample&) noexcept {
  z_.setZero();
}

Status SuperTwistingLaw::update(const TrackingError& e, const ReferenceSample& r, Vec& y) noexcept {
  y.resize(n_);
  for (int i = 0; i < n_; ++i) {
    const double s = e.x2[i] + spec_.beta * e.x1[i];
    y[i] = r.a[i] + spec_.beta * e.x2[i] + spec_.k1[i] * std::sqrt(std::abs(s)) * sgn(s) + z_[i];
    z_[i] += dt_ * spec_.k2[i] * sgn(s);
    s_[i] = s;
  }
  return all_finite(y) ? Status::kOk : Status::kNotFinite;
}

// ---------------------------------------------------------------- factory

std::unique_ptr<AccelerationLaw> make_sosm(const LawSpec& s) {
  return std::make_unique<SosmLaw>(s.sosm);
}
std::unique_ptr<AccelerationLaw> make_pd(const LawSpec& s) { return std::make_unique<PdLaw>(s.pd); }
std::unique_ptr<AccelerationLaw> make_smc(const LawSpec& s) {
  return std::make_unique<SmcLaw>(s.smc);
}
std::unique_ptr<AccelerationLaw> make_super_twisting(const LawSpec& s) {
  return std::make_unique<SuperTwistingLaw>(s.super_twisting);
}

const LawInfo& law_info(LawSpec::Type t) {
  for (const LawInfo& l : kLaws)
    if (l.type == t) return l;
  throw Error(cat("law type ", static_cast<int>(t), ": not in the registry (kLaws)"));
}

std::unique_ptr<AccelerationLaw> make_law(const LawSpec& spec) {
  return law_info(spec.type).make(spec);
}

SuperTwistingSpec SuperTwistingSpec::from_w_max(double beta, const Vec& w_max) {
  SuperTwistingSpec s;
  s.beta = beta;
  if (w_max.size() > 0) {
    s.k1 = 1.5 * w_max.cwiseSqrt();
    s.k2 = 1.1 * w_max;
  }
  return s;
}

std::string_view SosmLaw::name() const noexcept { return name_of(kLawNames, LawSpec::Type::kSosm); }
std::string_view PdLaw::name() const noexcept { return name_of(kLawNames, LawSpec::Type::kPd); }
std::string_view SmcLaw::name() const noexcept { return name_of(kLawNames, LawSpec::Type::kSmc); }
std::string_view SuperTwistingLaw::name() const noexcept {
  return name_of(kLawNames, LawSpec::Type::kSuperTwisting);
}

std::string to_string(LawSpec::Type t) { return std::string(name_of(kLawNames, t)); }
std::string to_string(SosmForm f) { return std::string(name_of(kSosmFormNames, f)); }

}  // namespace splitloop::control

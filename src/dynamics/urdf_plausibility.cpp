// The plausibility of a checked URDF (urdf_check.hpp): values that are most
// likely in another unit, each one warning naming file, line, element and the
// unit probably meant.

#include <tinyxml.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

#include "splitloop/core/error.hpp"
#include "urdf_check.hpp"

namespace splitloop::dynamics::detail {
namespace {

/// The numbers of an attribute already checked to parse (check_numbers).
std::vector<double> numbers(const char* text) {
  std::vector<double> out;
  const std::string_view s(text ? text : "");
  for (std::size_t i = 0; i < s.size();) {
    while (i < s.size() && is_space(s[i])) ++i;
    const std::size_t start = i;
    while (i < s.size() && !is_space(s[i])) ++i;
    double x = 0;
    if (i > start && parse_number(s.substr(start, i - start), x)) out.push_back(x);
  }
  return out;
}

/// A number with 4 significant digits, for the conversions a warning offers.
std::string approx(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", x);
  return text;
}

class Plausibility {
 public:
  explicit Plausibility(const std::string& origin) : origin_(origin) {}
  std::vector<std::string> warnings;

  void joint(const TiXmlElement& j) {
    const std::string type = j.Attribute("type");
    const bool revolute = type == "revolute" || type == "continuous";
    const std::string name = label(j);
    if (const TiXmlElement* o = j.FirstChildElement("origin")) origin(*o, name);
    const TiXmlElement* l = j.FirstChildElement("limit");
    if (!l || type == "fixed") return;
    const auto value = [&](const char* attr) {
      const std::vector<double> x = numbers(l->Attribute(attr));
      return x.empty() ? std::nan("") : x.front();
    };
    const double lower = value("lower"), upper = value("upper"), velocity = value("velocity");
    // a bound beyond a full turn (a UR arm's +-2 pi, two turns of travel, is real)
    const double turn = 2.0 * M_PI * (1.0 + 1e-9);
    if (type == "revolute" && std::isfinite(lower) && std::isfinite(upper) &&
        (std::abs(lower) > turn || std::abs(upper) > turn))
      warn(*l, name + " <limit lower upper>",
           cat("a range of ", approx(lower), " .. ", approx(upper), " rad (",
               approx((upper - lower) * 180.0 / M_PI),
               " deg of travel): degrees? URDF limits are radians (", approx(lower), " .. ",
               approx(upper), " deg is ", approx(lower * M_PI / 180.0), " .. ",
               approx(upper * M_PI / 180.0), " rad)"));
    if (revolute && velocity > 20.0)
      warn(*l, name + " <limit velocity>",
           cat("velocity ", approx(velocity), " rad/s, beyond any arm's joint: deg/s? (",
               approx(velocity), " deg/s is ", approx(velocity * M_PI / 180.0), " rad/s)"));
    if (type == "prismatic" && velocity > 10.0)
      warn(*l, name + " <limit velocity>",
           cat("velocity ", approx(velocity), " m/s: mm/s? (", approx(velocity), " mm/s is ",
               approx(velocity * 1e-3), " m/s)"));
    if (type == "prismatic" && std::isfinite(lower) && std::isfinite(upper) && upper - lower > 10.0)
      warn(*l, name + " <limit lower upper>",
           cat("a travel of ", approx(upper - lower), " m: mm? (", approx(upper - lower), " mm is ",
               approx((upper - lower) * 1e-3), " m)"));
  }

  void link(const TiXmlElement& l) {
    const TiXmlElement* in = l.FirstChildElement("inertial");
    if (!in) return;
    const std::string name = label(l);
    if (const TiXmlElement* o = in->FirstChildElement("origin")) origin(*o, name + " <inertial>");
    double mass = std::nan("");
    if (const TiXmlElement* m = in->FirstChildElement("mass")) {
      const std::vector<double> x = numbers(m->Attribute("value"));
      if (!x.empty()) mass = x.front();
      if (mass > 1000.0)
        warn(*m, name + " <mass>",
             cat(approx(mass), " kg, beyond any arm's link: grams? (", approx(mass), " g is ",
                 approx(mass * 1e-3), " kg)"));
    }
    const TiXmlElement* i = in->FirstChildElement("inertia");
    if (!i || !(mass > 0.0)) return;
    double largest = 0.0;
    for (const char* k : {"ixx", "iyy", "izz"}) {
      const std::vector<double> x = numbers(i->Attribute(k));
      if (!x.empty()) largest = std::max(largest, std::abs(x.front()));
    }
    // the radius of gyration sqrt(I / m): a link's is centimetres to a metre
    const double radius = std::sqrt(largest / mass);
    if (radius > 10.0)
      warn(*i, name + " <inertia>",
           cat("a radius of gyration sqrt(I/m) of ", approx(radius), " m (I = ", approx(largest),
               " kg m^2 for ", approx(mass), " kg): kg mm^2 or g mm^2? (", approx(largest),
               " kg mm^2 is ", approx(largest * 1e-6), " kg m^2)"));
  }

 private:
  void origin(const TiXmlElement& o, const std::string& owner) {
    const std::vector<double> xyz = numbers(o.Attribute("xyz"));
    double far = 0.0;
    for (double x : xyz) far = std::max(far, std::abs(x));
    if (far > 10.0)
      warn(o, owner + " <origin xyz>",
           cat("an offset of ", approx(far), " m, beyond any arm: mm? (", approx(far), " mm is ",
               approx(far * 1e-3), " m)"));
    const std::vector<double> rpy = numbers(o.Attribute("rpy"));
    double turn = 0.0;
    for (double x : rpy) turn = std::max(turn, std::abs(x));
    if (turn > 2.0 * M_PI + 1e-9)
      warn(o, owner + " <origin rpy>",
           cat("an angle of ", approx(turn), " rad, more than a turn: degrees? (", approx(turn),
               " deg is ", approx(turn * M_PI / 180.0), " rad)"));
  }

  void warn(const TiXmlElement& e, const std::string& where, const std::string& what) {
    warnings.push_back(cat(origin_, ":", e.Row(), ": ", where, ": ", what));
  }

  const std::string& origin_;
};

}  // namespace

std::vector<std::string> plausibility(const TiXmlDocument& doc, const std::string& origin) {
  Plausibility p(origin);
  const TiXmlElement* root = doc.RootElement();
  if (!root) return {};
  for (const TiXmlElement* j = root->FirstChildElement("joint"); j;
       j = j->NextSiblingElement("joint"))
    p.joint(*j);
  for (const TiXmlElement* l = root->FirstChildElement("link"); l;
       l = l->NextSiblingElement("link"))
    p.link(*l);
  return p.warnings;
}

}  // namespace splitloop::dynamics::detail

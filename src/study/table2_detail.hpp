#pragma once
// What the Table 2 study, its results file and its report share (private
// to the experiment module).

#include <string>
#include <vector>

#include "splitloop/study/table2.hpp"

namespace splitloop::study::table2_detail {

using control::ReferenceType;
using node::Placement;

/// x with `precision` decimals; "diverged" for NaN or Inf.
std::string fmt(double x, int precision = 4);
std::string ref_name(ReferenceType r);
/// Numbers as the YAML text a sweep axis holds.
std::vector<std::string> texts(const std::vector<double>& xs);
/// The point of a sweep with these axis values, or nullptr.
const SweepPoint* point(const SweepResult& s, const std::vector<std::string>& values);

}  // namespace splitloop::study::table2_detail

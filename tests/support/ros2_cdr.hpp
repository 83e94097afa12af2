#pragma once
// ROS 2 messages for the DDS tests: XCDR1 written from the OMG CDR rules (not
// by Cyclone DDS), to check the bridge's bytes against; and a
// trajectory_msgs/JointTrajectory in the generated C type, as a ROS 2 node
// writes it.

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "ros2_msgs.h"  // the bridge's generated types (src/dds/ros2_msgs.idl)
#include "splitloop/dds/bridge.hpp"

namespace splitloop::test {

// XCDR1, little endian: a 4-byte encapsulation header (CDR_LE), then each
// primitive aligned to its own size counted from the end of that header; a
// string is its length with the NUL, its bytes and the NUL; a sequence its
// count, then its elements.
class Xcdr1 {
 public:
  void u32(std::uint32_t v) { put(&v, 4); }
  void i32(std::int32_t v) { put(&v, 4); }
  void f64(double v) { put(&v, 8); }
  void str(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size() + 1));
    bytes.insert(bytes.end(), s.begin(), s.end());
    bytes.push_back(0);
  }
  void f64s(const std::vector<double>& v) {
    u32(static_cast<std::uint32_t>(v.size()));
    for (double x : v) f64(x);
  }
  std::vector<std::uint8_t> bytes{0x00, 0x01, 0x00, 0x00};

 private:
  void put(const void* p, std::size_t n) {
    while ((bytes.size() - 4) % n != 0) bytes.push_back(0);
    const auto* c = static_cast<const std::uint8_t*>(p);
    bytes.insert(bytes.end(), c, c + n);  // this machine is little-endian, as CDR_LE
  }
};

/// trajectory_msgs/JointTrajectory in XCDR1, field by field as ROS 2 defines it.
inline std::vector<std::uint8_t> xcdr1(const dds::TrajectoryMessage& m) {
  Xcdr1 x;
  x.i32(m.stamp_sec);  // header.stamp
  x.u32(m.stamp_nanosec);
  x.str("");  // header.frame_id
  x.u32(static_cast<std::uint32_t>(m.joint_names.size()));
  for (const std::string& n : m.joint_names) x.str(n);
  x.u32(static_cast<std::uint32_t>(m.points.size()));
  for (const auto& p : m.points) {
    x.f64s(p.positions);
    x.f64s(p.velocities);
    x.f64s({});    // accelerations
    x.f64s({});    // effort
    x.i32(p.sec);  // time_from_start
    x.u32(p.nanosec);
  }
  return x.bytes;
}

/// A point of a JointTrajectory at `t` s from its start.
inline dds::TrajectoryMessage::Point trajectory_point(std::vector<double> q, double t,
                                                      std::vector<double> v = {}) {
  dds::TrajectoryMessage::Point p;
  p.positions = std::move(q);
  p.velocities = std::move(v);
  p.sec = static_cast<std::int32_t>(t);
  p.nanosec = static_cast<std::uint32_t>((t - static_cast<double>(p.sec)) * 1e9 + 0.5);
  return p;
}

/// The message in the generated C type (`msg`, for dds_write), pointing into
/// a copy of `m` that it keeps.
class JointTrajectoryC {
 public:
  explicit JointTrajectoryC(dds::TrajectoryMessage m) : m_(std::move(m)) {
    for (std::string& n : m_.joint_names) names_.push_back(n.data());
    for (auto& p : m_.points) {
      trajectory_msgs_msg_dds__JointTrajectoryPoint_& c = points_.emplace_back();
      std::memset(&c, 0, sizeof c);
      c.positions = {size(p.positions), size(p.positions), data(p.positions), false};
      c.velocities = {size(p.velocities), size(p.velocities), data(p.velocities), false};
      c.time_from_start = {p.sec, p.nanosec};
    }
    msg.header.stamp = {m_.stamp_sec, m_.stamp_nanosec};
    msg.header.frame_id = empty_;
    msg.joint_names = {static_cast<std::uint32_t>(names_.size()),
                       static_cast<std::uint32_t>(names_.size()), names_.data(), false};
    msg.points = {static_cast<std::uint32_t>(points_.size()),
                  static_cast<std::uint32_t>(points_.size()), points_.data(), false};
  }
  JointTrajectoryC(const JointTrajectoryC&) = delete;
  JointTrajectoryC& operator=(const JointTrajectoryC&) = delete;
  trajectory_msgs_msg_dds__JointTrajectory_ msg{};

 private:
  static std::uint32_t size(const std::vector<double>& v) {
    return static_cast<std::uint32_t>(v.size());
  }
  static double* data(std::vector<double>& v) { return v.empty() ? nullptr : v.data(); }
  dds::TrajectoryMessage m_;
  char empty_[1] = "";
  std::vector<char*> names_;
  std::vector<trajectory_msgs_msg_dds__JointTrajectoryPoint_> points_;
};

}  // namespace splitloop::test

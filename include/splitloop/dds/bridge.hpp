#pragma once
// The DDS bridge: a running MC's or RC's robots and health on a DDS network
// (Eclipse Cyclone DDS), under the topic names and types ROS 2 uses, so that
// `ros2 topic echo` on a ROS 2 machine of the same domain sees them:
//
//   RC: /<ns>/robot_<id>/joint_states     sensor_msgs/msg/JointState
//       (position, velocity, and effort: the torque applied)
//   MC: /<ns>/mc/robot_<id>/joint_states  sensor_msgs/msg/JointState
//       (position and velocity from the robot's newest sample answered;
//        effort only where the MC computes the torque, central)
//   both: /diagnostics                    diagnostic_msgs/msg/DiagnosticArray
//       (monitor::McHealth / RcHealth)
//
// On DDS a ROS topic /a/b is the topic "rt/a/b" of type
// <package>::msg::dds_::<Type>_. The bridge runs on its own thread, reading
// the live figures (node/telemetry.hpp); the control loop stays on its own
// UDP link and never waits for it. docs/monitoring.md says more.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "splitloop/runtime/telemetry.hpp"

namespace splitloop::dds {

struct BridgeConfig {
  int domain = 0;                // the DDS domain: ROS_DOMAIN_ID, 0..232
  std::string ns = "splitloop";  // the topics' ROS namespace (no leading or trailing '/')
  double state_hz = 50;          // each robot's joint state at most this often (new states only)
  double health_hz = 1;          // /diagnostics, as ROS diagnostic updaters publish it
};

/// Throws splitloop::Error naming the field, what it must be and what it is.
void validate(const BridgeConfig& c);

/// A robot's id and its joints' names (from its model), for JointState.name.
struct RobotJoints {
  std::uint32_t robot_id = 0;
  std::vector<std::string> names;
};

/// The ROS topic of a robot's joint state: /<ns>/robot_<id>/joint_states (RC),
/// /<ns>/mc/robot_<id>/joint_states (MC).
std::string joint_state_topic(const std::string& ns, bool mc, std::uint32_t robot_id);
/// The DDS topic name ROS 2 gives a ROS topic: "rt" followed by it.
std::string dds_topic_name(const std::string& ros_topic);

/// The DDS type names ROS 2 gives the messages published.
inline constexpr const char* kJointStateType = "sensor_msgs::msg::dds_::JointState_";
inline constexpr const char* kDiagnosticArrayType = "diagnostic_msgs::msg::dds_::DiagnosticArray_";

class Bridge {
 public:
  /// An MC, every shard of it. `hardware_id` names the process in each
  /// status (e.g. its address). Throws splitloop::Error if the configuration
  /// is invalid or the domain cannot be joined.
  Bridge(std::vector<const runtime::McLive*> shards, std::vector<RobotJoints> joints,
         std::string hardware_id, BridgeConfig config);
  /// An RC.
  Bridge(const runtime::RcLive& rc, std::vector<RobotJoints> joints, std::string hardware_id,
         BridgeConfig config);
  ~Bridge();
  Bridge(const Bridge&) = delete;
  Bridge& operator=(const Bridge&) = delete;

  /// Joint-state messages and /diagnostics messages written so far.
  std::uint64_t states_published() const noexcept { return states_.load(); }
  std::uint64_t health_published() const noexcept { return health_.load(); }

 private:
  struct Dds;
  struct Source;
  void start(std::vector<RobotJoints> joints);
  void run();
  void publish_states();  // each robot's newest state, if new since the last
  void publish_health();  // one DiagnosticArray

  BridgeConfig config_;
  std::unique_ptr<Source> source_;
  std::unique_ptr<Dds> dds_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> states_{0}, health_{0};
  std::thread thread_;
};

}  // namespace splitloop::dds

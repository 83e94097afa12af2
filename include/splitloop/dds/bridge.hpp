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
// and takes, for each robot whose reference the RC generates (split),
//   RC: /<ns>/robot_<id>/joint_trajectory trajectory_msgs/msg/JointTrajectory
//       (joint_trajectory_controller's topic: joints matched by name,
//        time_from_start honoured, a new message replaces the motion;
//        checked here, followed by the loop: docs/motion.md, "ROS 2")
//
// On DDS a ROS topic /a/b is the topic "rt/a/b" of type
// <package>::msg::dds_::<Type>_. The bridge runs on its own thread, reading
// the live figures (runtime/telemetry.hpp); the control loop stays on its own
// UDP link and never waits for it. docs/monitoring.md says more.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "splitloop/core/time.hpp"
#include "splitloop/core/types.hpp"
#include "splitloop/motion/path.hpp"
#include "splitloop/runtime/telemetry.hpp"

namespace splitloop::runtime {
class PathInbox;
}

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
  /// RC: where the robot's JointTrajectory messages go (nullptr: not
  /// subscribed), and what they are checked against: the model's position
  /// limits and the limits of goals (the tracker's).
  runtime::PathInbox* paths = nullptr;
  Vec lower{}, upper{};
  motion::Limits limits{};
};

/// One JointTrajectory as it arrived (trajectory_msgs/msg/JointTrajectory;
/// accelerations and effort are not used: the motion generator reaches
/// each point with zero acceleration).
struct TrajectoryMessage {
  struct Point {
    std::vector<double> positions, velocities;
    std::int32_t sec = 0;  // time_from_start
    std::uint32_t nanosec = 0;
  };
  std::int32_t stamp_sec = 0;  // header.stamp; 0: start on arrival
  std::uint32_t stamp_nanosec = 0;
  std::vector<std::string> joint_names;
  std::vector<Point> points;
};

/// The path `m` asks of `robot`: joints matched by name (every joint of the
/// robot, each once, in any order), one point per message point, velocities
/// as given on every point or, given on none, chosen (motion::fill_velocities),
/// the last at rest; then motion::check_path. `start_realtime`: header.stamp
/// on CLOCK_REALTIME [ns] (0 when zero). Returns "" or why it is refused.
std::string to_path(const TrajectoryMessage& m, const RobotJoints& robot, motion::TimedPath& out,
                    TimeNs& start_realtime);

/// The ROS topic of a robot's joint state: /<ns>/robot_<id>/joint_states (RC),
/// /<ns>/mc/robot_<id>/joint_states (MC).
std::string joint_state_topic(const std::string& ns, bool mc, std::uint32_t robot_id);
/// The ROS topic a robot's trajectories are taken from: /<ns>/robot_<id>/joint_trajectory.
std::string joint_trajectory_topic(const std::string& ns, std::uint32_t robot_id);
/// The DDS topic name ROS 2 gives a ROS topic: "rt" followed by it.
std::string dds_topic_name(const std::string& ros_topic);

/// The DDS type names ROS 2 gives the messages published.
inline constexpr const char* kJointStateType = "sensor_msgs::msg::dds_::JointState_";
inline constexpr const char* kDiagnosticArrayType = "diagnostic_msgs::msg::dds_::DiagnosticArray_";
inline constexpr const char* kJointTrajectoryType = "trajectory_msgs::msg::dds_::JointTrajectory_";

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
  /// JointTrajectory messages taken, and of those refused here (each said on stderr).
  std::uint64_t trajectories_received() const noexcept { return trajectories_.load(); }
  std::uint64_t trajectories_refused() const noexcept { return refused_.load(); }

 private:
  struct Dds;
  struct Source;
  void start(std::vector<RobotJoints> joints);
  void run();
  void publish_states();  // each robot's newest state, if new since the last
  void publish_health();  // one DiagnosticArray
  struct Input;
  void take(Input& in);  // a robot's new JointTrajectory messages

  BridgeConfig config_;
  std::unique_ptr<Source> source_;
  std::unique_ptr<Dds> dds_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> states_{0}, health_{0}, trajectories_{0}, refused_{0};
  std::thread thread_;
};

}  // namespace splitloop::dds

#pragma once
// A DDS subscriber, the way a ROS 2 tool subscribes: a participant of its
// own in the bridge's domain, readers of the ROS 2 types by topic name
// (reliable, keep last), the samples copied out into plain structs; the
// publications the domain's discovery announced (what `ros2 topic list -t`
// shows); and a publisher of JointTrajectory, as a ROS 2 planner publishes
// it, that can also send bytes of its own making. Tests keep DDS on the loopback interface, in a
// domain and a namespace of their own, so that runs in parallel never see each other.

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <functional>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "ros2_msgs.h"  // the bridge's generated types (src/dds/ros2_msgs.idl)
#include "splitloop/core/error.hpp"

namespace splitloop::test {

/// DDS on the loopback interface only, unicast discovery: works on any
/// machine, multicast or not. Set before the first participant is created
/// (and inherited by child processes).
inline void keep_dds_on_loopback() {
  setenv("CYCLONEDDS_URI",
         "<CycloneDDS><Domain Id=\"any\"><General><Interfaces><NetworkInterface name=\"lo\"/>"
         "</Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery>"
         "<ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>50"
         "</MaxAutoParticipantIndex><Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>"
         "</Domain></CycloneDDS>",
         1);
}

/// A domain of this test process's own (ROS allows 0..232).
inline int own_dds_domain() { return 10 + static_cast<int>(getpid() % 200); }

struct JointStateMsg {
  double stamp = 0;  // header.stamp [s since the epoch]
  std::string frame_id;
  std::vector<std::string> name;
  std::vector<double> position, velocity, effort;
};

struct StatusMsg {
  int level = -1;
  std::string name, message, hardware_id;
  std::map<std::string, std::string> values;
};

struct Publication {
  std::string topic, type;
  bool reliable = false;
};

class DdsSubscriber {
 public:
  explicit DdsSubscriber(int domain) {
    participant_ = dds_create_participant(static_cast<dds_domainid_t>(domain), nullptr, nullptr);
    if (participant_ < 0) throw Error(cat("test subscriber: ", dds_strretcode(participant_)));
    publications_ =
        dds_create_reader(participant_, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  }
  ~DdsSubscriber() { dds_delete(participant_); }
  DdsSubscriber(const DdsSubscriber&) = delete;
  DdsSubscriber& operator=(const DdsSubscriber&) = delete;

  /// A reader of sensor_msgs/JointState on a DDS topic ("rt/..."): its handle.
  dds_entity_t joint_states(const std::string& topic) {
    return reader(&sensor_msgs_msg_dds__JointState__desc, topic);
  }
  dds_entity_t diagnostics() {
    return reader(&diagnostic_msgs_msg_dds__DiagnosticArray__desc, "rt/diagnostics");
  }

  std::vector<JointStateMsg> take_joint_states(dds_entity_t reader) {
    std::vector<JointStateMsg> out;
    take(reader, [&](const void* p) {
      const auto& m = *static_cast<const sensor_msgs_msg_dds__JointState_*>(p);
      JointStateMsg& j = out.emplace_back();
      j.stamp = m.header.stamp.sec + m.header.stamp.nanosec * 1e-9;
      j.frame_id = m.header.frame_id;
      for (std::uint32_t i = 0; i < m.name._length; ++i) j.name.emplace_back(m.name._buffer[i]);
      j.position.assign(m.position._buffer, m.position._buffer + m.position._length);
      j.velocity.assign(m.velocity._buffer, m.velocity._buffer + m.velocity._length);
      j.effort.assign(m.effort._buffer, m.effort._buffer + m.effort._length);
    });
    return out;
  }

  /// Each DiagnosticArray taken: its statuses.
  std::vector<std::vector<StatusMsg>> take_diagnostics(dds_entity_t reader) {
    std::vector<std::vector<StatusMsg>> out;
    take(reader, [&](const void* p) {
      const auto& m = *static_cast<const diagnostic_msgs_msg_dds__DiagnosticArray_*>(p);
      auto& array = out.emplace_back();
      for (std::uint32_t i = 0; i < m.status._length; ++i) {
        const auto& s = m.status._buffer[i];
        StatusMsg& st = array.emplace_back();
        st.level = s.level;
        st.name = s.name;
        st.message = s.message;
        st.hardware_id = s.hardware_id;
        for (std::uint32_t k = 0; k < s.values._length; ++k)
          st.values[s.values._buffer[k].key] = s.values._buffer[k].value;
      }
    });
    return out;
  }

  /// The serialized form of each sample taken (encapsulation header first),
  /// exactly as it travelled.
  std::vector<std::vector<std::uint8_t>> take_serialized(dds_entity_t reader) {
    std::vector<std::vector<std::uint8_t>> out;
    for (;;) {
      ddsi_serdata* sd[8] = {};
      dds_sample_info_t info[8];
      const int n = dds_takecdr(reader, sd, 8, info, DDS_ANY_STATE);
      if (n <= 0) break;
      for (int i = 0; i < n; ++i) {
        if (info[i].valid_data) {
          std::vector<std::uint8_t>& b = out.emplace_back(ddsi_serdata_size(sd[i]));
          ddsi_serdata_to_ser(sd[i], 0, b.size(), b.data());
        }
        ddsi_serdata_unref(sd[i]);
      }
    }
    return out;
  }

  /// A reader of trajectory_msgs/JointTrajectory on a DDS topic.
  dds_entity_t joint_trajectories(const std::string& topic) {
    return reader(&trajectory_msgs_msg_dds__JointTrajectory__desc, topic);
  }
  /// A writer of trajectory_msgs/JointTrajectory (reliable, keep last 1,
  /// ROS 2's default publisher QoS).
  dds_entity_t trajectory_writer(const std::string& topic) {
    const dds_entity_t t =
        dds_create_topic(participant_, &trajectory_msgs_msg_dds__JointTrajectory__desc,
                         topic.c_str(), nullptr, nullptr);
    if (t < 0) throw Error(cat("test publisher: topic ", topic, ": ", dds_strretcode(t)));
    dds_qos_t* qos = dds_create_qos();
    dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
    const dds_entity_t w = dds_create_writer(participant_, t, qos, nullptr);
    dds_delete_qos(qos);
    if (w < 0) throw Error(cat("test publisher: writer of ", topic, ": ", dds_strretcode(w)));
    return w;
  }
  /// Whether `writer` has found `readers` readers (discovery is not instant).
  static bool matched(dds_entity_t writer, std::uint32_t readers) {
    dds_publication_matched_status_t st{};
    return dds_get_publication_matched_status(writer, &st) == DDS_RETCODE_OK &&
           st.current_count >= readers;
  }
  /// Writes serialized bytes (encapsulation header first) as one sample of
  /// the type of `reader`'s last taken sample: what a ROS 2 node's bytes are.
  /// `reader` must have a sample to take (its type is what is written).
  static bool write_serialized(dds_entity_t writer, dds_entity_t reader,
                               const std::vector<std::uint8_t>& bytes) {
    ddsi_serdata* sd[1] = {};
    dds_sample_info_t info[1];
    if (dds_takecdr(reader, sd, 1, info, DDS_ANY_STATE) != 1) return false;
    const ddsi_sertype* type = sd[0]->type;
    ddsrt_iovec_t iov;
    iov.iov_base = const_cast<std::uint8_t*>(bytes.data());
    iov.iov_len = static_cast<ddsrt_iov_len_t>(bytes.size());
    ddsi_serdata* out = ddsi_serdata_from_ser_iov(type, SDK_DATA, 1, &iov, bytes.size());
    ddsi_serdata_unref(sd[0]);
    return out && dds_writecdr(writer, out) == DDS_RETCODE_OK;  // (it takes `out`)
  }

  /// Every publication discovery has announced so far in the domain.
  std::vector<Publication> publications() {
    take(publications_, [&](const void* p) {
      const auto& e = *static_cast<const dds_builtintopic_endpoint_t*>(p);
      Publication& pub = seen_.emplace_back();
      pub.topic = e.topic_name;
      pub.type = e.type_name;
      dds_reliability_kind_t kind{};
      dds_duration_t blocking = 0;
      pub.reliable =
          dds_qget_reliability(e.qos, &kind, &blocking) && kind == DDS_RELIABILITY_RELIABLE;
    });
    return seen_;
  }

 private:
  dds_entity_t reader(const dds_topic_descriptor_t* type, const std::string& name) {
    const dds_entity_t topic = dds_create_topic(participant_, type, name.c_str(), nullptr, nullptr);
    if (topic < 0) throw Error(cat("test subscriber: topic ", name, ": ", dds_strretcode(topic)));
    dds_qos_t* qos = dds_create_qos();
    dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1000);
    const dds_entity_t r = dds_create_reader(participant_, topic, qos, nullptr);
    dds_delete_qos(qos);
    if (r < 0) throw Error(cat("test subscriber: reader of ", name, ": ", dds_strretcode(r)));
    return r;
  }

  static void take(dds_entity_t reader, const std::function<void(const void*)>& each) {
    for (;;) {
      void* samples[16] = {};
      dds_sample_info_t info[16];
      const dds_return_t n = dds_take(reader, samples, info, 16, 16);
      if (n <= 0) break;
      for (int i = 0; i < n; ++i)
        if (info[i].valid_data) each(samples[i]);
      dds_return_loan(reader, samples, n);
    }
  }

  dds_entity_t participant_ = 0, publications_ = 0;
  std::vector<Publication> seen_;
};

/// Calls `poll` every 10 ms until it returns true or `seconds` pass.
inline bool eventually(double seconds, const std::function<bool()>& poll) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    if (poll()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return poll();
}

}  // namespace splitloop::test

// What makes a participant's components visible in the ROS 2 graph: ros_discovery_info
// (rmw_dds_common/msg/ParticipantEntitiesInfo, reliable, transient-local, keep-last 1), a
// sample listing each node with the gids of its readers and writers, published again on
// every change, as ROS 2's rmw layers do. `ros2 node list` and `ros2 topic info -v` read it.
// The Gid is 16 bytes, as in ROS 2 Iron and later (Jazzy, Lyrical); Humble's is 24.
#pragma once

#include <mutex>
#include <string>
#include <vector>

#include "zenith/dds/types.hpp"

namespace zenith::dds {

inline constexpr const char* kRosDiscoveryTopic = "ros_discovery_info";

// A node's fully qualified ROS 2 name: "/robot1/localizer", "/localizer" in the root
// namespace (`ros_namespace` as in topic names, with or without its leading slash).
std::string RosNodeName(const std::string& ros_namespace, const std::string& name);

class RosGraph final : public EndpointListener {
 public:
  explicit RosGraph(const Participant& participant);
  // A node with no endpoints yet is listed all the same. `ros_namespace` as in topic names
  // ("robot1", "" for the root); it is published as ROS 2 writes it ("/robot1", "/").
  void AddNode(const std::string& ros_namespace, const std::string& name);

  void Added(const std::string& node_namespace, const std::string& node_name,
             const dds_guid_t& guid, bool is_writer) override;
  void Removed(const dds_guid_t& guid) override;

 private:
  struct Node {
    std::string ros_namespace, name;  // as published
    std::vector<dds_guid_t> readers, writers;
  };
  Node& NodeLocked(const std::string& ros_namespace, const std::string& name);
  void PublishLocked();

  Publisher<rmw_dds_common_msg_dds__ParticipantEntitiesInfo_> writer_;
  dds_guid_t participant_gid_;
  std::mutex mutex_;
  std::vector<Node> nodes_;
};

}  // namespace zenith::dds

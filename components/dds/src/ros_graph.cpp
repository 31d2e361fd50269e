#include "zenith/dds/ros_graph.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>

namespace zenith::dds {

namespace {

std::string RosNamespace(const std::string& ns) {
  if (ns.empty()) return "/";
  return ns.front() == '/' ? ns : "/" + ns;
}

bool SameGuid(const dds_guid_t& a, const dds_guid_t& b) {
  return std::memcmp(a.v, b.v, sizeof a.v) == 0;
}

rmw_dds_common_msg_dds__Gid_ ToGid(const dds_guid_t& guid) {
  rmw_dds_common_msg_dds__Gid_ gid{};
  static_assert(sizeof gid.data == sizeof guid.v, "a ROS 2 gid is a DDS GUID");
  std::memcpy(gid.data, guid.v, sizeof gid.data);
  return gid;
}

}  // namespace

std::string RosNodeName(const std::string& ros_namespace, const std::string& name) {
  const std::string ns = RosNamespace(ros_namespace);
  return ns == "/" ? "/" + name : ns + "/" + name;
}

RosGraph::RosGraph(const Participant& participant)
    : writer_(participant, kRosDiscoveryTopic, QosProfile::kLatched),
      participant_gid_(GuidOf(participant.get())) {}

RosGraph::Node& RosGraph::NodeLocked(const std::string& ros_namespace, const std::string& name) {
  const std::string ns = RosNamespace(ros_namespace);
  for (Node& n : nodes_)
    if (n.ros_namespace == ns && n.name == name) return n;
  nodes_.push_back({ns, name, {}, {}});
  return nodes_.back();
}

void RosGraph::AddNode(const std::string& ros_namespace, const std::string& name) {
  std::lock_guard<std::mutex> lock(mutex_);
  NodeLocked(ros_namespace, name);
  PublishLocked();
}

void RosGraph::Added(const std::string& node_namespace, const std::string& node_name,
                     const dds_guid_t& guid, bool is_writer) {
  std::lock_guard<std::mutex> lock(mutex_);
  Node& node = NodeLocked(node_namespace, node_name);
  (is_writer ? node.writers : node.readers).push_back(guid);
  PublishLocked();
}

void RosGraph::Removed(const dds_guid_t& guid) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (Node& n : nodes_) {
    for (auto* list : {&n.readers, &n.writers}) {
      list->erase(std::remove_if(list->begin(), list->end(),
                                 [&](const dds_guid_t& g) { return SameGuid(g, guid); }),
                  list->end());
    }
  }
  PublishLocked();
}

void RosGraph::PublishLocked() {
  std::vector<rmw_dds_common_msg_dds__NodeEntitiesInfo_> nodes(nodes_.size());
  std::vector<std::vector<rmw_dds_common_msg_dds__Gid_>> readers(nodes_.size()),
      writers(nodes_.size());
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    for (const auto& g : nodes_[i].readers) readers[i].push_back(ToGid(g));
    for (const auto& g : nodes_[i].writers) writers[i].push_back(ToGid(g));
    auto& n = nodes[i];
    // Bounded strings (string<256>) are arrays in the generated C type: cut to fit.
    std::snprintf(n.node_namespace, sizeof n.node_namespace, "%s", nodes_[i].ros_namespace.c_str());
    std::snprintf(n.node_name, sizeof n.node_name, "%s", nodes_[i].name.c_str());
    n.reader_gid_seq._length = n.reader_gid_seq._maximum =
        static_cast<std::uint32_t>(readers[i].size());
    n.reader_gid_seq._buffer = readers[i].data();
    n.writer_gid_seq._length = n.writer_gid_seq._maximum =
        static_cast<std::uint32_t>(writers[i].size());
    n.writer_gid_seq._buffer = writers[i].data();
  }
  rmw_dds_common_msg_dds__ParticipantEntitiesInfo_ info{};
  info.gid = ToGid(participant_gid_);
  info.node_entities_info_seq._length = info.node_entities_info_seq._maximum =
      static_cast<std::uint32_t>(nodes.size());
  info.node_entities_info_seq._buffer = nodes.data();
  writer_.Write(info);
}

}  // namespace zenith::dds

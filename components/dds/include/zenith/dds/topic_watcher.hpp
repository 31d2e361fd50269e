// The topics on the domain as discovery reports them: every writer and reader from the
// DCPSPublication and DCPSSubscription built-in topics, with their type names. Cyclone's
// own built-in topics (DCPS*) are left out. For tools that follow what appears (zenith
// topics, the web monitor finding every robot's namespace).
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

#include "zenith/dds/dds.hpp"

namespace zenith::dds {

struct TopicEndpoints {
  std::set<std::string> types;
  int writers = 0;
  int readers = 0;
};

class TopicWatcher {
 public:
  explicit TopicWatcher(const Participant& participant);
  // Reads what discovery reported since the last call; returns the topics seen for the
  // first time, in name order.
  std::vector<std::string> Poll();
  // Every topic seen so far (endpoints that left are still counted).
  const std::map<std::string, TopicEndpoints>& topics() const { return topics_; }

 private:
  Entity publications_, subscriptions_;
  std::set<std::string> endpoints_seen_;  // GUIDs
  std::map<std::string, TopicEndpoints> topics_;
};

}  // namespace zenith::dds

// The DDS side of the web monitor: finds every robot from discovery (a writer of
// rt/<ns>/zenith/pose), subscribes its poses, ground truth and debug overlay, the fleet's
// map and rt/diagnostics, and feeds a FleetView. A malformed sample is counted and
// skipped, never taken into the view.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "zenith/dds/topic_watcher.hpp"
#include "zenith/dds/types.hpp"
#include "zenith/web/fleet_view.hpp"

namespace zenith::web {

class FleetSubscriptions {
 public:
  // namespaces: only these robots (empty: every robot discovery finds).
  FleetSubscriptions(const dds::Participant& participant, FleetView& view,
                     std::vector<std::string> namespaces = {});
  ~FleetSubscriptions();

  // Takes what arrived into the view; looks for new robots at most once a second.
  void Poll();
  // Waits up to `timeout` for a pose of any robot.
  void Wait(std::chrono::milliseconds timeout);

  std::uint64_t bad_samples() const { return bad_samples_; }
  const std::string& last_error() const { return last_error_; }
  std::vector<std::string> robots() const;

 private:
  struct Robot;
  void Follow(const std::string& ns);
  void Bad(const std::string& what);

  const dds::Participant& participant_;
  FleetView& view_;
  std::set<std::string> only_;
  dds::TopicWatcher topics_;
  std::int64_t next_discovery_ns_ = 0;
  std::map<std::string, std::unique_ptr<Robot>> robots_;
  dds::Subscriber<zenith_msgs_msg_dds__LandmarkMap_> maps_;
  dds::Subscriber<diagnostic_msgs_msg_dds__DiagnosticArray_> diagnostics_;
  std::uint64_t bad_samples_ = 0;
  std::string last_error_;
};

}  // namespace zenith::web

// Component reports on rt/diagnostics as ROS 2's diagnostic_msgs/DiagnosticArray (the
// topic /diagnostics, where rqt_runtime_monitor and diagnostic_aggregator look): one
// DiagnosticStatus per component, named after its ROS 2 node (/<namespace>/<component>),
// hardware_id the container, the report's values as KeyValue pairs.
#pragma once

#include <string>
#include <vector>

#include "zenith/dds/types.hpp"
#include "zenith/runtime/status.hpp"

namespace zenith::runtime {

struct ComponentReport {
  std::string name;         // the node: /<namespace>/<component>
  std::string hardware_id;  // the container (its launch name)
  StatusReport report;
};

std::string DiagnosticsTopic();  // rt/diagnostics

class DiagnosticsWriter {
 public:
  explicit DiagnosticsWriter(const dds::Participant& participant);
  // One DiagnosticArray holding every report, stamped now.
  void Write(const std::vector<ComponentReport>& reports);

 private:
  dds::Publisher<diagnostic_msgs_msg_dds__DiagnosticArray_> writer_;
};

// The reports of a received array; a status with a null string or an unknown level is an
// InputError naming the field.
std::vector<ComponentReport> ParseDiagnostics(const diagnostic_msgs_msg_dds__DiagnosticArray_& msg);

}  // namespace zenith::runtime

// What the DDS commands (topics, echo, lifecycle, monitor) share: joining the domain from
// --domain / --dds-config, samples as JSON, and hosting components in this process.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "cli.hpp"
#include "zenith/dds/types.hpp"
#include "zenith/runtime/container.hpp"

namespace zenith::cli {

// --domain (default $ZENITH_DOMAIN_ID or 0) and --dds-config (default $CYCLONEDDS_URI).
std::vector<OptionSpec> DdsOptions();
// The domain --domain or $ZENITH_DOMAIN_ID names (0 when neither); UsageError beyond 229.
int DomainFromArgs(const ParsedArgs& args);
std::unique_ptr<dds::Participant> ParticipantFromArgs(const ParsedArgs& args);

// A YAML scalar in double quotes (paths and names may hold ':' or spaces).
std::string YamlQuoted(const std::string& text);

// Runs the launch's components in this process (zenith stargazer, zenith monitor --web)
// until SIGINT, SIGTERM or `duration_s`; `on_status` runs every 2 s while they run,
// `on_stopped` once they have stopped. Returns 1 when one does not start (each reason on
// stderr, prefixed with `command`), 3 when one faulted, else 0.
int HostComponents(const runtime::LaunchFile& launch, const std::string& command, double duration_s,
                   const std::function<void(runtime::Container&)>& on_status = {},
                   const std::function<void(runtime::Container&)>& on_stopped = {});

// "/robot1/zenith/pose" or "robot1/zenith/pose" (ROS 2 names) or "rt/robot1/zenith/pose"
// (a DDS topic name) -> the DDS topic name.
std::string DdsTopicName(const std::string& name);

// Samples as one-line JSON objects, field names as in the IDL.
std::string ToJson(const zenith_msgs_msg_dds__Pose_& m);
std::string ToJson(const zenith_msgs_msg_dds__LandmarkMap_& m);
std::string ToJson(const zenith_msgs_msg_dds__LandmarkObservations_& m);
std::string ToJson(const zenith_msgs_msg_dds__Image_& m);  // without the pixels
std::string ToJson(const zenith_msgs_msg_dds__CalibrationRequest_& m);
std::string ToJson(const zenith_msgs_msg_dds__CalibrationResult_& m);
std::string ToJson(const zenith_msgs_msg_dds__LifecycleCommand_& m);
std::string ToJson(const zenith_msgs_msg_dds__ComponentState_& m);
std::string ToJson(const diagnostic_msgs_msg_dds__DiagnosticArray_& m);  // values as an object
std::string ToJson(const geometry_msgs_msg_dds__PoseWithCovarianceStamped_& m);
std::string ToJson(const tf2_msgs_msg_dds__TFMessage_& m);
std::string ToJson(const sensor_msgs_msg_dds__Image_& m);            // without the pixels
std::string ToJson(const sensor_msgs_msg_dds__CompressedImage_& m);  // without the bytes
std::string ToJson(const sensor_msgs_msg_dds__CameraInfo_& m);

}  // namespace zenith::cli

// What the DDS commands (topics, echo, lifecycle, monitor) share: joining the domain from
// --domain / --dds-config, and samples as JSON.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "cli.hpp"
#include "zenith/dds/types.hpp"

namespace zenith::cli {

// --domain (default $ZENITH_DOMAIN_ID or 0) and --dds-config (default $CYCLONEDDS_URI).
std::vector<OptionSpec> DdsOptions();
// The domain --domain or $ZENITH_DOMAIN_ID names (0 when neither); UsageError beyond 229.
int DomainFromArgs(const ParsedArgs& args);
std::unique_ptr<dds::Participant> ParticipantFromArgs(const ParsedArgs& args);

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
std::string ToJson(const sensor_msgs_msg_dds__Image_& m);  // without the pixels
std::string ToJson(const sensor_msgs_msg_dds__CameraInfo_& m);

}  // namespace zenith::cli

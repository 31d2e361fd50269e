// The generated IDL types known to the DDS wrapper.
#pragma once

#include <chrono>
#include <cstdint>

#include "diagnostic_msgs/msg/DiagnosticArray.h"
#include "geometry_msgs/msg/PoseWithCovarianceStamped.h"
#include "rmw_dds_common/msg/ParticipantEntitiesInfo.h"
#include "sensor_msgs/msg/CameraInfo.h"
#include "sensor_msgs/msg/CompressedImage.h"
#include "sensor_msgs/msg/Image.h"
#include "tf2_msgs/msg/TFMessage.h"
#include "zenith/dds/dds.hpp"
#include "zenith_msgs/msg/Calibration.h"
#include "zenith_msgs/msg/Image.h"
#include "zenith_msgs/msg/LandmarkMap.h"
#include "zenith_msgs/msg/LandmarkObservations.h"
#include "zenith_msgs/msg/Lifecycle.h"
#include "zenith_msgs/msg/Pose.h"

namespace zenith::dds {
// The wall clock now (CLOCK_REALTIME) as a builtin_interfaces/Time, for headers.
inline builtin_interfaces_msg_dds__Time_ StampNow() {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                      std::chrono::system_clock::now().time_since_epoch())
                      .count();
  return {static_cast<std::int32_t>(ns / 1000000000), static_cast<std::uint32_t>(ns % 1000000000)};
}
}  // namespace zenith::dds

ZENITH_DDS_TYPE(zenith_msgs_msg_dds__Pose_, zenith_msgs_msg_dds__Pose__desc);
ZENITH_DDS_TYPE(zenith_msgs_msg_dds__LandmarkMap_, zenith_msgs_msg_dds__LandmarkMap__desc);
ZENITH_DDS_TYPE(zenith_msgs_msg_dds__LandmarkObservations_,
                zenith_msgs_msg_dds__LandmarkObservations__desc);
ZENITH_DDS_TYPE(zenith_msgs_msg_dds__Image_, zenith_msgs_msg_dds__Image__desc);
ZENITH_DDS_TYPE(zenith_msgs_msg_dds__CalibrationRequest_,
                zenith_msgs_msg_dds__CalibrationRequest__desc);
ZENITH_DDS_TYPE(zenith_msgs_msg_dds__CalibrationResult_,
                zenith_msgs_msg_dds__CalibrationResult__desc);
ZENITH_DDS_TYPE(zenith_msgs_msg_dds__LifecycleCommand_,
                zenith_msgs_msg_dds__LifecycleCommand__desc);
ZENITH_DDS_TYPE(zenith_msgs_msg_dds__ComponentState_, zenith_msgs_msg_dds__ComponentState__desc);
ZENITH_DDS_TYPE(geometry_msgs_msg_dds__PoseWithCovarianceStamped_,
                geometry_msgs_msg_dds__PoseWithCovarianceStamped__desc);
ZENITH_DDS_TYPE(tf2_msgs_msg_dds__TFMessage_, tf2_msgs_msg_dds__TFMessage__desc);
ZENITH_DDS_TYPE(sensor_msgs_msg_dds__Image_, sensor_msgs_msg_dds__Image__desc);
ZENITH_DDS_TYPE(sensor_msgs_msg_dds__CompressedImage_, sensor_msgs_msg_dds__CompressedImage__desc);
ZENITH_DDS_TYPE(sensor_msgs_msg_dds__CameraInfo_, sensor_msgs_msg_dds__CameraInfo__desc);
ZENITH_DDS_TYPE(rmw_dds_common_msg_dds__ParticipantEntitiesInfo_,
                rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc);
ZENITH_DDS_TYPE(diagnostic_msgs_msg_dds__DiagnosticArray_,
                diagnostic_msgs_msg_dds__DiagnosticArray__desc);

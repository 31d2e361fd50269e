// Detection stage 11: a second look at half resolution when groups of dots made no
// landmark. Averaging 2 x 2 pixels halves the noise, so landmarks too faint for the
// full-resolution level (the edge of the illuminator's beam, dim LEDs) come out there.
// The landmarks already found are painted over, and a frame whose dots all made
// landmarks is not looked at again. Landmarks need a pitch of 4 px at half resolution
// (8 px as captured).
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "zenith/camera_model/camera_model.hpp"
#include "zenith/detect/detection.hpp"

namespace zenith::detect {

// The camera model of a region's half-resolution image: its pixel (u, v) averages the
// captured pixels region.x + 2u .. + 1 and region.y + 2v .. + 1.
CameraModel HalfResolutionCamera(const CameraModel& camera, const cv::Rect& region);

// The region averaged over 2 x 2 pixels, with the landmarks already found painted over
// with the background around them.
cv::Mat HalfResolution(const cv::Mat& image, const cv::Rect& region,
                       const std::vector<const Detection*>& found);

// A detection in a region's half-resolution image, in the captured image's pixels.
Detection ToFullResolution(Detection half, const cv::Rect& region);

}  // namespace zenith::detect

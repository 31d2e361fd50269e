// Detection stage 11: a second look where groups of dots made no landmark, at two
// scales. Averaging 2 x 2 pixels halves the noise, so landmarks too faint for the
// full-resolution level (the edge of the illuminator's beam, dim LEDs) come out at half
// resolution; they need a pitch of 4 px there (8 px as captured). Landmarks of 4-8 px
// pitch, a wide lens's corners, would merge there: a 3 x 3 Gaussian at full resolution
// (sigma about a small dot's radius) lifts them out of the noise instead, keeping 4 px
// apart. The landmarks already found are painted over, and a frame whose dots all made
// landmarks is not looked at again.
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

// The image smoothed by a 3 x 3 Gaussian of sigma_px, with the landmarks already found
// painted over with the background around them.
cv::Mat Smoothed(const cv::Mat& image, double sigma_px, const std::vector<const Detection*>& found);

// The factor by which that Gaussian scales white noise (about 0.40 at sigma 0.8 px): the
// smoothed image's noise is the frame's times it.
double SmoothingNoiseGain(double sigma_px);

// A detection in a region's half-resolution image, in the captured image's pixels.
Detection ToFullResolution(Detection half, const cv::Rect& region);

}  // namespace zenith::detect

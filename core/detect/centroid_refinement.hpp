// Detection stage 10: an accepted landmark's dots re-measured in the image, background
// subtracted, in windows sized from its dots (cells lit without a blob take the cap),
// then its homography through every dot, its centre and its yaw in the image.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "candidate.hpp"

namespace zenith::detect {

class CentroidRefiner {
 public:
  // `diameters_px`: the blobs' equivalent diameters, indexed as the fit's dot_of_cell.
  CentroidRefiner(const cv::Mat& image, const FittingGeometry& geometry,
                  const std::vector<double>& diameters_px, const CentroidOptions& options);

  // The candidate's detection with its dots, centre, yaw, pitch and residual.
  Detection Refine(Candidate& candidate);

 private:
  const cv::Mat& image_;
  const FittingGeometry& geometry_;
  const std::vector<double>& diameters_px_;
  const CentroidOptions& options_;
  std::vector<Eigen::Vector2d> grid_, fitted_;  // one landmark's dots, for its homography
};

}  // namespace zenith::detect

#include "zenith/localize/predicted_search.hpp"

#include <algorithm>
#include <cmath>

#include "zenith/io/error.hpp"
#include "zenith/landmark/codec.hpp"

namespace zenith::localize {

bool PredictedSearchOptions::IsValid(std::string* why) const {
  if (min_landmarks < 1) {
    if (why) *why = "predicted_search.min_landmarks must be >= 1";
    return false;
  }
  return true;
}

namespace {

bool Near(const detect::Detection& d, const Eigen::Vector2d& centre_px, double pitch_px) {
  return (d.center_px - centre_px).norm() < 2.0 * std::max(d.pitch_px, pitch_px);
}

}  // namespace

PredictedSearch SearchPredicted(const cv::Mat& image, const detect::Detector& detector,
                                const Localizer& localizer, const RobotPose& pose,
                                const detect::DetectionResult& detection) {
  PredictedSearch search;
  const LandmarkMap& map = localizer.map();
  const CameraModel& camera = localizer.camera();
  const double max_radius = localizer.image_radius_normalized();
  const Eigen::Isometry3d T_camera_world = pose.T_world_camera.inverse();
  double reach_m = 0.0;  // from a landmark's centre to its corner cells' centres, at most
  for (const auto& [name, type] : map.landmark_types)
    reach_m = std::max(reach_m, 1.5 * std::sqrt(2.0) * type.pitch_m);
  const auto near_a_landmark = [&](const Eigen::Vector2d& centre_px, double pitch_px) {
    for (const detect::Detection& d : detection.landmarks)
      if (Near(d, centre_px, pitch_px)) return true;
    return false;
  };
  for (const MapLandmark& landmark : map.landmarks) {
    // Most of a site's map is out of view: its centre alone tells, with the reach of a
    // landmark's corner cells.
    const Eigen::Vector3d centre_camera =
        T_camera_world * Eigen::Vector3d(landmark.x_m, landmark.y_m, landmark.z_m);
    if (!(centre_camera.z() > 0.0) ||
        centre_camera.head<2>().norm() > max_radius * centre_camera.z() + reach_m)
      continue;
    bool found_already = false;
    for (const detect::Detection& d : detection.landmarks) found_already |= d.id == landmark.id;
    if (found_already) continue;
    const LandmarkType* type = map.FindType(landmark.type);
    if (!type) continue;
    const Eigen::Isometry3d T_camera_landmark = T_camera_world * landmark.T_world_landmark();
    detect::PredictedLandmark predicted{landmark.id, landmark.type, *type, {}};
    bool in_view = true;
    for (int k = 0; k < kCellCount && in_view; ++k) {
      const Eigen::Vector3d p = T_camera_landmark * type->CellCenter_L(CellOfBit(k));
      // In front of the camera, within the image's rays, projected inside the image.
      in_view = p.z() > 0.0 && p.head<2>().norm() < max_radius * p.z();
      if (!in_view) break;
      const auto px = camera.Project(p);
      in_view = px && px->x() >= 0.0 && px->y() >= 0.0 && px->x() <= camera.width_px - 1.0 &&
                px->y() <= camera.height_px - 1.0;
      if (in_view) predicted.cell_px[k] = *px;
    }
    if (!in_view) continue;
    const Eigen::Vector2d centre_px = 0.25 * (predicted.cell_px[5] + predicted.cell_px[6] +
                                              predicted.cell_px[9] + predicted.cell_px[10]);
    const double pitch_px = (predicted.cell_px[3] - predicted.cell_px[0]).norm() / 3.0;
    if (near_a_landmark(centre_px, pitch_px)) continue;
    ++search.looked_for;
    detect::PredictedCheck check =
        detector.CheckPredicted(image, predicted, detection.threshold.noise_dn);
    if (check.detection)
      search.found.push_back(std::move(*check.detection));
    else
      search.rejected.push_back({centre_px, check.reason});
  }
  return search;
}

FrameLocalization LocalizeFrame(const cv::Mat& image, const detect::Detector& detector,
                                const Localizer& localizer, std::int64_t time_ns,
                                const PredictedSearchOptions& options,
                                const std::optional<Eigen::Vector3d>& gravity_base,
                                LocateSummary* summary) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("predicted search options: " + why);
  FrameLocalization frame;
  frame.detection = detector.Detect(image);
  frame.pose = localizer.Locate(frame.detection.landmarks, time_ns, gravity_base, summary);
  if (!options.enabled || !frame.pose ||
      static_cast<int>(frame.pose->landmarks_used.size()) < options.min_landmarks)
    return frame;
  PredictedSearch search =
      SearchPredicted(image, detector, localizer, *frame.pose, frame.detection);
  auto& rejected = frame.detection.rejected;
  rejected.insert(rejected.end(), search.rejected.begin(), search.rejected.end());
  if (search.found.empty()) return frame;
  frame.predicted_landmarks = static_cast<int>(search.found.size());
  // An unknown ID read where the map's landmark is found was that landmark misread (a dot
  // missed or a speck taken for one): it is no observation of another landmark.
  auto& unknown = frame.detection.unknown;
  unknown.erase(std::remove_if(unknown.begin(), unknown.end(),
                               [&](const detect::Detection& u) {
                                 for (const detect::Detection& d : search.found)
                                   if (Near(d, u.center_px, u.pitch_px)) return true;
                                 return false;
                               }),
                unknown.end());
  for (detect::Detection& d : search.found) frame.detection.landmarks.push_back(std::move(d));
  if (auto again = localizer.Locate(frame.detection.landmarks, time_ns, gravity_base, summary))
    frame.pose = std::move(again);
  return frame;
}

}  // namespace zenith::localize

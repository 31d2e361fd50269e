// The pipeline: stages 1-6, then sub-pixel dot centroids, ID decode against the map,
// and the landmark's centre and in-image yaw.
#include "zenith/detect/detector.hpp"

#include <algorithm>
#include <cmath>

#include "zenith/geometry/homography.hpp"
#include "zenith/io/error.hpp"

namespace zenith::detect {

bool CentroidOptions::IsValid(std::string* why) const {
  auto fail = [why](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  if (!(window_pitch_fraction > 0.0 && window_pitch_fraction <= 0.5)) {
    return fail("centroid.window_pitch_fraction must be in (0, 0.5]");
  }
  if (iterations < 1 || iterations > 20) return fail("centroid.iterations must be in 1..20");
  return true;
}

bool DetectorOptions::IsValid(std::string* why) const {
  std::string reason;
  const auto check = [&](bool ok, const char* stage) {
    if (!ok && why) *why = std::string(stage) + ": " + reason;
    return ok;
  };
  return check(threshold.IsValid(&reason), "threshold") && check(blobs.IsValid(&reason), "blobs") &&
         check(filter.IsValid(&reason), "filter") && check(grouping.IsValid(&reason), "grouping") &&
         check(reference.IsValid(&reason), "reference") && check(grid.IsValid(&reason), "grid") &&
         check(centroid.IsValid(&reason), "centroid");
}

Detector::Detector(DetectorOptions options) : options_(std::move(options)) {
  std::string why;
  if (!options_.IsValid(&why)) throw InputError("detector options: " + why);
}

void Detector::SetCamera(std::optional<CameraModel> camera) { camera_ = std::move(camera); }
void Detector::SetMap(std::optional<LandmarkMap> map) { map_ = std::move(map); }
void Detector::SetDefaultType(const std::string& name, const LandmarkType& type) {
  default_type_name_ = name;
  default_type_ = type;
}

namespace {

// Background-subtracted centroid in a disc window, re-centred each iteration. The
// background is the lower quartile of a ring just outside the window, which tolerates a
// neighbouring dot entering part of the ring.
template <typename T>
Eigen::Vector2d RefineCentroid(const cv::Mat& image, Eigen::Vector2d c, double radius, int iterations) {
  std::vector<double> ring;
  for (int it = 0; it < iterations; ++it) {
    const double outer = radius + 1.5;
    const int u0 = std::max(0, static_cast<int>(std::floor(c.x() - outer)));
    const int u1 = std::min(image.cols - 1, static_cast<int>(std::ceil(c.x() + outer)));
    const int v0 = std::max(0, static_cast<int>(std::floor(c.y() - outer)));
    const int v1 = std::min(image.rows - 1, static_cast<int>(std::ceil(c.y() + outer)));
    ring.clear();
    for (int v = v0; v <= v1; ++v) {
      const T* row = image.ptr<T>(v);
      for (int u = u0; u <= u1; ++u) {
        const double r = std::hypot(u - c.x(), v - c.y());
        if (r > radius && r <= outer) ring.push_back(row[u]);
      }
    }
    if (ring.empty()) return c;
    std::nth_element(ring.begin(), ring.begin() + ring.size() / 4, ring.end());
    const double background = ring[ring.size() / 4];
    double w = 0, wu = 0, wv = 0;
    for (int v = v0; v <= v1; ++v) {
      const T* row = image.ptr<T>(v);
      for (int u = u0; u <= u1; ++u) {
        if (std::hypot(u - c.x(), v - c.y()) > radius) continue;
        const double weight = std::max(0.0, row[u] - background);
        w += weight;
        wu += weight * u;
        wv += weight * v;
      }
    }
    if (w <= 0.0) return c;
    const Eigen::Vector2d next(wu / w, wv / w);
    const bool converged = (next - c).squaredNorm() < 1e-6;
    c = next;
    if (converged) break;
  }
  return c;
}

}  // namespace

DetectionResult Detector::Detect(const cv::Mat& image) const {
  if (image.empty()) return {};
  if (image.channels() != 1 || (image.depth() != CV_8U && image.depth() != CV_16U)) {
    throw InputError("detector: expected an 8- or 16-bit single-channel image");
  }
  if (camera_ && (camera_->width_px != image.cols || camera_->height_px != image.rows)) {
    throw InputError("calibration is for " + std::to_string(camera_->width_px) + "x" +
                     std::to_string(camera_->height_px) + " images, the image is " + std::to_string(image.cols) +
                     "x" + std::to_string(image.rows));
  }
  DetectionResult result;
  result.threshold = ComputeThreshold(image, options_.threshold);
  const BlobResult blobs = ExtractBlobs(image, result.threshold.level_dn, result.threshold.background_dn,
                                        result.threshold.full_scale_dn, options_.blobs);
  result.blob_count = static_cast<int>(blobs.blobs.size());
  result.overflow = blobs.overflow;
  if (blobs.overflow) return result;

  const std::vector<int> kept = FilterBlobs(blobs.blobs, options_.filter);
  result.dot_count = static_cast<int>(kept.size());
  std::vector<Eigen::Vector2d> raw(kept.size()), points(kept.size());
  std::vector<double> diameters(kept.size()), flux(kept.size());
  for (std::size_t i = 0; i < kept.size(); ++i) {
    const Blob& b = blobs.blobs[kept[i]];
    raw[i] = b.centroid_px;
    points[i] = camera_ ? camera_->UndistortPixel(b.centroid_px) : b.centroid_px;
    diameters[i] = b.EquivalentDiameterPx();
    flux[i] = b.weight;
  }
  // Ideal (fitting) geometry back to captured pixels.
  const auto to_raw = [this](const Eigen::Vector2d& p) -> Eigen::Vector2d {
    if (!camera_) return p;
    return camera_->NormalizedToPixel(camera_->Distort(camera_->PixelToNormalized(p)));
  };
  const auto inside = [&](const Eigen::Vector2d& p, double margin) {
    const Eigen::Vector2d q = to_raw(p);
    return q.x() >= margin && q.y() >= margin && q.x() <= image.cols - 1 - margin && q.y() <= image.rows - 1 - margin;
  };

  const auto groups = GroupBlobs(points, diameters, options_.grouping);
  result.group_count = static_cast<int>(groups.size());

  struct Accepted {
    Detection detection;
    GridFit fit;
    bool known;
  };
  std::vector<Accepted> accepted;
  for (const auto& group : groups) {
    for (const ReferenceTriple& triple : FindReferenceTriples(points, group, options_.reference)) {
      GridFit fit = FitGrid(points, flux, group, triple, options_.grid, inside);
      if (fit.verdict != GridVerdict::kOk) {
        result.rejected.push_back({raw[triple.b], ToString(fit.verdict)});
        continue;
      }
      // The ID: under the default type without a map; with a map, under each of its
      // types' handedness, and it must be in the map with that type.
      Detection d;
      bool known = false;
      if (!map_) {
        const DecodeResult decoded = DecodePattern(fit.pattern, default_type_.mirrored);
        if (decoded.status != DecodeStatus::kOk) {
          result.rejected.push_back({raw[triple.b], ToString(decoded.status)});
          continue;
        }
        d.id = decoded.id;
        d.type = default_type_name_;
        known = true;
      } else {
        int matches = 0;
        DecodeResult plain = DecodePattern(fit.pattern, false);
        for (bool mirrored : {false, true}) {
          const DecodeResult decoded = DecodePattern(fit.pattern, mirrored);
          if (decoded.status != DecodeStatus::kOk) continue;
          const MapLandmark* entry = map_->Find(decoded.id);
          if (!entry || map_->FindType(entry->type)->mirrored != mirrored) continue;
          ++matches;
          d.id = decoded.id;
          d.type = entry->type;
        }
        if (matches > 1) {
          result.rejected.push_back({raw[triple.b], "ambiguous: matches two map entries"});
          continue;
        }
        if (matches == 0) {
          if (plain.status != DecodeStatus::kOk) {
            result.rejected.push_back({raw[triple.b], ToString(plain.status)});
            continue;
          }
          d.id = plain.id;
          d.type = default_type_name_;
        }
        known = matches == 1;
      }
      accepted.push_back({std::move(d), std::move(fit), known});
    }
  }

  // A dot claimed by two decoded candidates makes both ambiguous.
  std::vector<int> claims(points.size(), 0);
  for (const auto& a : accepted) {
    for (int g : a.fit.dot_of_cell) {
      if (g >= 0) ++claims[g];
    }
  }
  for (auto& a : accepted) {
    bool shared = false;
    for (int g : a.fit.dot_of_cell) shared = shared || (g >= 0 && claims[g] > 1);
    if (shared) {
      result.rejected.push_back({to_raw(ApplyHomography(a.fit.H_image_grid, {1.5, 1.5})), "ambiguous: shares dots"});
      continue;
    }
    Detection& d = a.detection;
    d.pitch_px = a.fit.pitch_px;
    d.rms_cells = a.fit.rms_cells;
    std::vector<Eigen::Vector2d> grid, fitted;
    const double radius_cap = options_.centroid.window_pitch_fraction * a.fit.pitch_px;
    for (int k = 0; k < kCellCount; ++k) {
      const int g = a.fit.dot_of_cell[k];
      if (g < 0) continue;
      Eigen::Vector2d c = raw[g];
      if (options_.centroid.refine) {
        const Blob& b = blobs.blobs[kept[g]];
        const double radius = std::max(1.5, std::min(radius_cap, 0.5 * b.EquivalentDiameterPx() + 1.5));
        c = image.depth() == CV_8U ? RefineCentroid<std::uint8_t>(image, c, radius, options_.centroid.iterations)
                                   : RefineCentroid<std::uint16_t>(image, c, radius, options_.centroid.iterations);
      }
      d.dots.push_back({k, c});
      const Cell cell = CellOfBit(k);
      grid.emplace_back(cell.x, cell.y);
      fitted.push_back(camera_ ? camera_->UndistortPixel(c) : c);
    }
    const Eigen::Matrix3d H = FitProjectiveOrAffine(grid, fitted).value_or(a.fit.H_image_grid);
    d.center_px = to_raw(ApplyHomography(H, {1.5, 1.5}));
    const Eigen::Vector2d ahead = to_raw(ApplyHomography(H, {1.5 + 1e-3, 1.5}));
    d.yaw_image_rad = std::atan2(ahead.y() - d.center_px.y(), ahead.x() - d.center_px.x());
    (a.known ? result.landmarks : result.unknown).push_back(std::move(d));
  }
  return result;
}

}  // namespace zenith::detect

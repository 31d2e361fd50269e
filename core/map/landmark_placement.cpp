#include "landmark_placement.hpp"

#include <Eigen/SparseCholesky>
#include <cmath>
#include <cstdint>
#include <deque>
#include <unordered_map>

#include "zenith/geometry/pose.hpp"

namespace zenith::map {

std::optional<MapLandmark> LandmarkFromCamera(const detect::Detection& d, const LandmarkType& type,
                                              const CameraModel& camera,
                                              const Eigen::Isometry3d& T_world_camera) {
  const Eigen::Vector2d* corners[3] = {nullptr, nullptr, nullptr};
  for (const auto& dot : d.dots) {
    if (dot.cell == 0) corners[0] = &dot.center_px;
    if (dot.cell == 3) corners[1] = &dot.center_px;
    if (dot.cell == 15) corners[2] = &dot.center_px;
  }
  if (!corners[0] || !corners[1] || !corners[2]) return std::nullopt;
  const Eigen::Vector2d a = camera.Undistort(*corners[0]), b = camera.Undistort(*corners[1]),
                        c = camera.Undistort(*corners[2]);
  const double legs = 0.5 * ((b - a).norm() + (c - b).norm());  // 3 pitches over the distance
  if (!(legs > 0)) return std::nullopt;
  const double depth_m = 3 * type.pitch_m / legs;
  const Eigen::Vector2d n = camera.Undistort(d.center_px);
  const Eigen::Vector3d centre_world =
      T_world_camera * (depth_m * Eigen::Vector3d(n.x(), n.y(), 1.0));
  const Eigen::Vector3d x_axis_world =
      T_world_camera.linear() * Eigen::Vector3d((b - a).x(), (b - a).y(), 0.0);
  MapLandmark l;
  l.id = d.id;
  l.type = d.type;
  l.x_m = centre_world.x();
  l.y_m = centre_world.y();
  l.z_m = centre_world.z();
  l.yaw_rad = std::atan2(x_axis_world.y(), x_axis_world.x());
  return l;
}

namespace {

// The relative pose of landmark j seen from landmark i (i < j by index in the map),
// summed over the frames that saw both.
struct PairSum {
  int i = 0, j = 0;
  double dyaw_first = 0;  // the first measurement: the others are summed around it
  double dyaw = 0, dz = 0;
  Eigen::Vector2d d_i = Eigen::Vector2d::Zero();  // offset of j in i's axes
  int count = 0;
};

// Solves the weighted graph Laplacian system over the unknowns for several right-hand
// sides: for each pair, value_j - value_i = measured (per column of `measured`).
// `unknown_index`: map index -> unknown index or -1 (an anchor, whose value is given).
Eigen::MatrixXd SolveLaplacian(const std::vector<PairSum>& pairs,
                               const std::vector<Eigen::VectorXd>& measured,
                               const std::vector<int>& unknown_index, int unknowns,
                               const Eigen::MatrixXd& anchor_values) {
  const int columns = static_cast<int>(anchor_values.cols());
  std::vector<Eigen::Triplet<double>> triplets;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(unknowns, columns);
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    const int ui = unknown_index[pairs[p].i], uj = unknown_index[pairs[p].j];
    if (ui < 0 && uj < 0) continue;
    const double w = pairs[p].count;
    const Eigen::VectorXd& m = measured[p];
    // w (x_j - x_i - m)^2: its gradient in x_j and x_i.
    if (uj >= 0) {
      triplets.emplace_back(uj, uj, w);
      rhs.row(uj) += w * m.transpose();
      if (ui >= 0)
        triplets.emplace_back(uj, ui, -w);
      else
        rhs.row(uj) += w * anchor_values.row(pairs[p].i);
    }
    if (ui >= 0) {
      triplets.emplace_back(ui, ui, w);
      rhs.row(ui) -= w * m.transpose();
      if (uj >= 0)
        triplets.emplace_back(ui, uj, -w);
      else
        rhs.row(ui) += w * anchor_values.row(pairs[p].j);
    }
  }
  Eigen::SparseMatrix<double> L(unknowns, unknowns);
  L.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(L);
  if (ldlt.info() != Eigen::Success) return {};
  Eigen::MatrixXd x = ldlt.solve(rhs);
  if (ldlt.info() != Eigen::Success || !x.allFinite()) return {};
  return x;
}

}  // namespace

AveragingSummary AverageRelativePoses(const std::vector<FrameObservation>& frames,
                                      const std::vector<CameraRig>& rigs,
                                      const std::set<int>& anchors, LandmarkMap* map) {
  AveragingSummary summary;
  const int n = static_cast<int>(map->landmarks.size());
  std::unordered_map<int, int> index;  // ID -> map index
  for (int k = 0; k < n; ++k) index[map->landmarks[k].id] = k;

  // Relative poses, frame by frame, in the level camera of the frame.
  std::unordered_map<std::uint64_t, std::size_t> pair_of;
  std::vector<PairSum> pairs;
  std::vector<std::pair<int, MapLandmark>> placed;
  for (const auto& f : frames) {
    placed.clear();
    const CameraRig& rig = rigs[f.rig];
    for (const auto& d : f.landmarks) {
      const auto it = index.find(d.id);
      const LandmarkType* type = map->FindType(d.type);
      if (it == index.end() || !type) continue;
      if (auto l = LandmarkFromCamera(d, *type, rig.camera, rig.robot.T_base_camera))
        placed.emplace_back(it->second, *l);
    }
    for (std::size_t a = 0; a < placed.size(); ++a) {
      for (std::size_t b = a + 1; b < placed.size(); ++b) {
        const bool ordered = placed[a].first < placed[b].first;
        const auto& [i, li] = ordered ? placed[a] : placed[b];
        const auto& [j, lj] = ordered ? placed[b] : placed[a];
        if (i == j) continue;
        const std::uint64_t key =
            (static_cast<std::uint64_t>(i) << 32) | static_cast<std::uint32_t>(j);
        auto [it, inserted] = pair_of.try_emplace(key, pairs.size());
        if (inserted) {
          pairs.push_back({});
          pairs.back().i = i, pairs.back().j = j;
          pairs.back().dyaw_first = WrapAngle(lj.yaw_rad - li.yaw_rad);
        }
        PairSum& s = pairs[it->second];
        s.dyaw += s.dyaw_first + WrapAngle(lj.yaw_rad - li.yaw_rad - s.dyaw_first);
        s.dz += lj.z_m - li.z_m;
        s.d_i +=
            Eigen::Rotation2Dd(-li.yaw_rad) * Eigen::Vector2d(lj.x_m - li.x_m, lj.y_m - li.y_m);
        ++s.count;
      }
    }
  }
  summary.pairs = static_cast<int>(pairs.size());

  // The landmarks connected to an anchor are the unknowns.
  std::vector<std::vector<std::size_t>> pairs_of(n);
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    pairs_of[pairs[p].i].push_back(p);
    pairs_of[pairs[p].j].push_back(p);
  }
  std::vector<int> unknown_index(n, -2);  // -2: not connected, -1: anchor
  std::deque<int> to_visit;
  for (int k = 0; k < n; ++k) {
    if (anchors.count(map->landmarks[k].id)) {
      unknown_index[k] = -1;
      to_visit.push_back(k);
    }
  }
  int unknowns = 0;
  while (!to_visit.empty()) {
    const int k = to_visit.front();
    to_visit.pop_front();
    for (const std::size_t p : pairs_of[k]) {
      const int other = pairs[p].i == k ? pairs[p].j : pairs[p].i;
      if (unknown_index[other] != -2) continue;
      unknown_index[other] = unknowns++;
      to_visit.push_back(other);
    }
  }
  if (unknowns == 0) return summary;
  std::vector<PairSum> connected;
  for (const auto& p : pairs)
    if (unknown_index[p.i] != -2 && unknown_index[p.j] != -2) connected.push_back(p);
  // Unconnected landmarks act as neither: their pairs were left out above.
  std::vector<int> solve_index(n);
  for (int k = 0; k < n; ++k) solve_index[k] = std::max(-1, unknown_index[k]);

  // Yaws: each pair's mean difference on the branch nearest the chained difference.
  Eigen::MatrixXd anchor_yaw(n, 1);
  for (int k = 0; k < n; ++k) anchor_yaw(k, 0) = map->landmarks[k].yaw_rad;
  std::vector<Eigen::VectorXd> measured_yaw;
  for (const auto& p : connected) {
    const double mean = p.dyaw / p.count;
    const double chained = anchor_yaw(p.j, 0) - anchor_yaw(p.i, 0);
    measured_yaw.push_back(Eigen::VectorXd::Constant(1, chained + WrapAngle(mean - chained)));
  }
  const Eigen::MatrixXd yaw =
      SolveLaplacian(connected, measured_yaw, solve_index, unknowns, anchor_yaw);
  if (yaw.rows() != unknowns) return summary;
  std::vector<double> yaw_of(n);
  for (int k = 0; k < n; ++k)
    yaw_of[k] = solve_index[k] >= 0 ? yaw(solve_index[k], 0) : map->landmarks[k].yaw_rad;

  // Positions and heights, the offsets turned into the world by the yaws found.
  Eigen::MatrixXd anchor_xyz(n, 3);
  for (int k = 0; k < n; ++k)
    anchor_xyz.row(k) << map->landmarks[k].x_m, map->landmarks[k].y_m, map->landmarks[k].z_m;
  std::vector<Eigen::VectorXd> measured_xyz;
  for (const auto& p : connected) {
    const Eigen::Vector2d d_world = Eigen::Rotation2Dd(yaw_of[p.i]) * (p.d_i / p.count);
    measured_xyz.push_back(Eigen::Vector3d(d_world.x(), d_world.y(), p.dz / p.count));
  }
  const Eigen::MatrixXd xyz =
      SolveLaplacian(connected, measured_xyz, solve_index, unknowns, anchor_xyz);
  if (xyz.rows() != unknowns) return summary;
  for (int k = 0; k < n; ++k) {
    if (solve_index[k] < 0) continue;
    MapLandmark& l = map->landmarks[k];
    l.x_m = xyz(solve_index[k], 0);
    l.y_m = xyz(solve_index[k], 1);
    l.z_m = xyz(solve_index[k], 2);
    l.yaw_rad = WrapAngle(yaw_of[k]);
    ++summary.corrected;
  }
  return summary;
}

}  // namespace zenith::map

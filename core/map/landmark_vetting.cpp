// Map vetting: ambiguous pairs, thin evidence, height outliers.
#include "zenith/map/landmark_vetting.hpp"

#include <algorithm>
#include <bitset>
#include <cmath>
#include <sstream>

#include "zenith/landmark/codec.hpp"

namespace zenith::map {

bool VettingOptions::IsValid(std::string* why) const {
  auto fail = [why](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  if (min_observations < 1) return fail("min_observations must be >= 1");
  if (!(max_height_deviation > 0.0)) return fail("max_height_deviation must be > 0");
  if (height_neighbours < 2) return fail("height_neighbours must be >= 2");
  return true;
}

const char* ToString(VettingRule rule) {
  switch (rule) {
    case VettingRule::kAmbiguous:
      return "ambiguous";
    case VettingRule::kFewObservations:
      return "few_observations";
    case VettingRule::kHeightOutlier:
      return "height_outlier";
  }
  return "unknown";
}

std::vector<VettingFinding> VetLandmarks(const LandmarkMap& map, const std::set<int>& established,
                                         const VettingOptions& o) {
  const auto& landmarks = map.landmarks;
  const int n = static_cast<int>(landmarks.size());
  const auto seen = [&](int i) { return landmarks[i].observations.value_or(1 << 30); };
  const auto is_established = [&](int i) {
    return established.count(landmarks[i].id) > 0 || !landmarks[i].observations;
  };
  const auto horizontal = [&](int i, int j) {
    return std::hypot(landmarks[i].x_m - landmarks[j].x_m, landmarks[i].y_m - landmarks[j].y_m);
  };
  std::vector<VettingFinding> findings;
  std::vector<bool> excluded(n, false);
  const auto report = [&](int i, VettingRule rule, int other, bool exclude, std::string reason) {
    excluded[i] = excluded[i] || exclude;
    findings.push_back({landmarks[i].id, rule, other, exclude, std::move(reason)});
  };

  // Ambiguity: pairs that cannot both be on the ceiling.
  for (int i = 0; i < n; ++i) {
    const LandmarkType* ti = map.FindType(landmarks[i].type);
    for (int j = i + 1; j < n; ++j) {
      const LandmarkType* tj = map.FindType(landmarks[j].type);
      if (!ti || !tj) continue;
      const double pitch = std::max(ti->pitch_m, tj->pitch_m);
      const double dot = std::max(ti->dot_diameter_m, tj->dot_diameter_m);
      const double d = horizontal(i, j);
      const int bits = static_cast<int>(
          std::bitset<16>(static_cast<unsigned>(landmarks[i].id ^ landmarks[j].id)).count());
      const bool overlap = d < 3 * pitch + dot, one_bit_near = bits == 1 && d < 4 * pitch;
      if (!overlap && !one_bit_near) continue;
      const auto text = [&](int other, int self_seen, int other_seen) {
        return std::string(overlap ? "overlaps" : "one bit from") + " landmark " +
               std::to_string(landmarks[other].id) + ", " + std::to_string(std::lround(d * 1000)) +
               " mm apart; seen in " + std::to_string(self_seen) + " frames, it in " +
               std::to_string(other_seen);
      };
      // The loser: fewer frames, never an established landmark; both on a tie.
      const bool ei = is_established(i), ej = is_established(j);
      const int si = seen(i), sj = seen(j);
      const bool i_loses = !ei && (ej || si < sj || si == sj);
      const bool j_loses = !ej && (ei || sj < si || si == sj);
      report(i, VettingRule::kAmbiguous, landmarks[j].id, i_loses, text(j, si, sj));
      report(j, VettingRule::kAmbiguous, landmarks[i].id, j_loses, text(i, sj, si));
    }
  }
  // Evidence.
  for (int i = 0; i < n; ++i) {
    if (!landmarks[i].observations || *landmarks[i].observations >= o.min_observations) continue;
    report(i, VettingRule::kFewObservations, 0, !is_established(i),
           "seen in " + std::to_string(*landmarks[i].observations) + " frames, fewer than " +
               std::to_string(o.min_observations));
  }
  // Height against the nearest neighbours still in the map.
  for (int i = 0; i < n; ++i) {
    std::vector<std::pair<double, double>> by_distance;  // (distance, height)
    for (int j = 0; j < n; ++j) {
      if (j != i && !excluded[j]) by_distance.emplace_back(horizontal(i, j), landmarks[j].z_m);
    }
    if (static_cast<int>(by_distance.size()) < 2) continue;
    const std::size_t k = std::min<std::size_t>(by_distance.size(), o.height_neighbours);
    std::partial_sort(by_distance.begin(), by_distance.begin() + k, by_distance.end());
    std::vector<double> heights;
    for (std::size_t m = 0; m < k; ++m) heights.push_back(by_distance[m].second);
    std::nth_element(heights.begin(), heights.begin() + k / 2, heights.end());
    const double median = heights[k / 2];
    const double deviation = std::abs(landmarks[i].z_m - median) / std::max(1e-9, median);
    if (deviation <= o.max_height_deviation) continue;
    std::ostringstream why;
    why.precision(3);
    why << "height " << landmarks[i].z_m << " m, " << std::lround(deviation * 100)
        << " % off its neighbours' median " << median << " m";
    report(i, VettingRule::kHeightOutlier, 0, !is_established(i) && !o.keep_height_outliers,
           why.str());
  }
  return findings;
}

std::set<int> ExcludedIds(const std::vector<VettingFinding>& findings) {
  std::set<int> ids;
  for (const auto& f : findings)
    if (f.excluded) ids.insert(f.id);
  return ids;
}

}  // namespace zenith::map

// Stage 4: single-linkage groups of dot blobs.
#include "zenith/detect/grouping.hpp"

#include <algorithm>
#include <numeric>

namespace zenith::detect {

bool GroupingOptions::IsValid(std::string* why) const {
  auto fail = [why](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  if (!(link_factor > 0.0)) return fail("link_factor must be > 0");
  if (!(min_dot_diameter_px > 0.0)) return fail("min_dot_diameter_px must be > 0");
  if (min_group_size < 4)
    return fail("min_group_size must be >= 4 (three references and one data dot)");
  if (max_group_size < min_group_size) return fail("max_group_size must be >= min_group_size");
  return true;
}

std::vector<std::vector<int>> GroupBlobs(const std::vector<Eigen::Vector2d>& points,
                                         const std::vector<double>& diameters_px,
                                         const GroupingOptions& o) {
  const int n = static_cast<int>(points.size());
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&parent](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  // Sorted by u, so each point only looks at the points within reach to its right.
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return points[a].x() < points[b].x(); });
  // The link scale is the smaller dot of the pair, so one large blob (a lamp fragment)
  // cannot reach across the ceiling.
  for (int i = 0; i < n; ++i) {
    const int a = order[i];
    const double reach = o.link_factor * std::max(diameters_px[a], o.min_dot_diameter_px);
    for (int j = i + 1; j < n && points[order[j]].x() - points[a].x() <= reach; ++j) {
      const int b = order[j];
      const double link = o.link_factor * std::max(std::min(diameters_px[a], diameters_px[b]),
                                                   o.min_dot_diameter_px);
      if ((points[a] - points[b]).squaredNorm() <= link * link) {
        const int ra = find(a), rb = find(b);
        if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
      }
    }
  }
  // Points by root, then index (a group's points stay in index order); groups in the
  // order of their smallest point, which is their root (links point to the smaller
  // root). A counting sort: roots are point indices.
  std::vector<int> root(n), first(n + 1, 0);
  for (int i = 0; i < n; ++i) ++first[(root[i] = find(i)) + 1];
  for (int i = 0; i < n; ++i) first[i + 1] += first[i];
  std::vector<int> by_root(n);
  {
    std::vector<int> next(first.begin(), first.end() - 1);
    for (int i = 0; i < n; ++i) by_root[next[root[i]]++] = i;
  }
  std::vector<std::vector<int>> groups;
  const auto kept = [&](int r) {
    const int size = first[r + 1] - first[r];
    return size >= o.min_group_size && size <= o.max_group_size;
  };
  int kept_count = 0;
  for (int r = 0; r < n; ++r) kept_count += kept(r);
  groups.reserve(kept_count);
  for (int r = 0; r < n; ++r) {
    if (kept(r)) groups.emplace_back(by_root.begin() + first[r], by_root.begin() + first[r + 1]);
  }
  return groups;
}

}  // namespace zenith::detect

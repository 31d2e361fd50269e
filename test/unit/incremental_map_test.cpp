// Incremental mapping: a local update (the frames since the map served, over that map)
// against a global solve over every frame. The mapper serves local updates between global
// solves; `map build --update` is the same call.
#include <gtest/gtest.h>

#include <iostream>

#include "support/warehouse.hpp"
#include "zenith/map/map_builder.hpp"

namespace zenith::map {
namespace {

TEST(IncrementalMap, ALocalUpdateExtendsTheServedMapAsAGlobalSolveWould) {
  const test::Warehouse w = test::MakeWarehouse(1);
  const std::size_t split = w.frames.size() * 4 / 5;  // the last fifth drives new lanes
  const std::vector<FrameObservation> first(w.frames.begin(), w.frames.begin() + split);
  const std::vector<FrameObservation> recent(w.frames.begin() + split, w.frames.end());
  MapBuildOptions options;
  options.reference_id = w.scene.map.landmarks.front().id;
  const auto& types = w.scene.map.landmark_types;
  const MapBuildResult served = BuildMap(first, w.camera, w.robot, types, options);
  const MapBuildResult local =
      BuildMap(recent, w.camera, w.robot, types, options, &served.optimized);
  const MapBuildResult global = BuildMap(w.frames, w.camera, w.robot, types, options);

  const test::MapError local_error = test::CompareWithTruth(w.scene.map, local.optimized);
  const test::MapError global_error = test::CompareWithTruth(w.scene.map, global.optimized);
  std::cout << "figure: served " << served.optimized.landmarks.size() << " landmarks; local update "
            << local.optimized.landmarks.size() << " landmarks in " << local.summary.solve_seconds
            << " s, global " << global.optimized.landmarks.size() << " in "
            << global.summary.solve_seconds << " s; shape error local "
            << 1e3 * local_error.shape_rms_m << " mm, global " << 1e3 * global_error.shape_rms_m
            << " mm\n";
  ASSERT_LT(served.optimized.landmarks.size(), global.optimized.landmarks.size());
  EXPECT_EQ(local.optimized.landmarks.size(), global.optimized.landmarks.size());
  // Each landmark's count: the served map's plus the recent frames' (not reset to the
  // recent frames'), close to the global solve's count of every frame (a frame the served
  // build could not locate yet is not counted there).
  for (const auto& g : global.optimized.landmarks) {
    const MapLandmark* l = local.optimized.Find(g.id);
    ASSERT_NE(l, nullptr) << "landmark " << g.id;
    const MapLandmark* s = served.optimized.Find(g.id);
    if (s) {
      EXPECT_GE(l->observations.value_or(-1), s->observations.value_or(0)) << g.id;
    }
    EXPECT_NEAR(l->observations.value_or(-1), g.observations.value_or(0),
                0.1 * g.observations.value_or(0))
        << "landmark " << g.id;
    if (g.id != options.reference_id) {
      EXPECT_TRUE(l->std_xy_m.has_value()) << "landmark " << g.id;
    }
  }
  // The served landmarks are held by their standard deviations, not re-solved from every
  // frame: the local map's shape is within half a millimetre of the global one's.
  EXPECT_LT(local_error.shape_rms_m, global_error.shape_rms_m + 0.0005);
}

}  // namespace
}  // namespace zenith::map

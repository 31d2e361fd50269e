// Map building time (chaining, optimisation, covariance) for the warehouse of
// test/support/warehouse.hpp: 100 landmarks / 2,000 frames and 4x that. The site-scale
// figures (up to 16x, memory, exponents) are zenith_map_scale_bench's.
#include <benchmark/benchmark.h>

#include "support/warehouse.hpp"
#include "zenith/map/map_builder.hpp"

namespace {

using namespace zenith;

void ZenithMapBuild(benchmark::State& state) {
  const test::Warehouse w = test::MakeWarehouse(static_cast<int>(state.range(0)));
  map::MapBuildOptions options;
  options.reference_id = w.scene.map.landmarks.front().id;
  map::MapBuildSummary summary;
  for (auto _ : state) {
    summary =
        map::BuildMap(w.frames, w.camera, w.robot, w.scene.map.landmark_types, options).summary;
  }
  state.counters["landmarks"] = summary.landmarks;
  state.counters["frames"] = summary.frames;
  state.counters["rms_px"] = summary.final_rms_px;
  state.counters["chain_s"] = summary.chaining_seconds;
  state.counters["optimise_s"] = summary.optimisation_seconds;
  state.counters["cov_s"] = summary.covariance_seconds;
}
BENCHMARK(ZenithMapBuild)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

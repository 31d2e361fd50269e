// Everything the detector says about every frame of every scenario, in 8- and 16-bit, at
// full precision, one line per item: built with the SIMD kernels and with the portable
// loops (ZENITH_PORTABLE_KERNELS), the two outputs must be the same text (make
// test-portable compares them).
//   usage: detect_digest FRAMES_PER_SCENARIO > digest.txt
#include <cstdio>
#include <cstdlib>
#include <string>

#include "zenith/detect/detector.hpp"
#include "zenith/sim/scenario.hpp"

namespace {

void Print(const char* kind, const zenith::detect::Detection& d) {
  std::printf("%s %d %s %.17g %.17g %.17g %.17g %.17g", kind, d.id, d.type.c_str(), d.center_px.x(),
              d.center_px.y(), d.yaw_image_rad, d.pitch_px, d.rms_cells);
  for (const auto& dot : d.dots)
    std::printf(" %d:%.17g,%.17g", dot.cell, dot.center_px.x(), dot.center_px.y());
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  const int frames = argc > 1 ? std::atoi(argv[1]) : 6;
  if (frames < 1) {
    std::fprintf(stderr, "usage: detect_digest FRAMES_PER_SCENARIO\n");
    return 2;
  }
  for (const auto& name : zenith::sim::ScenarioNames()) {
    const zenith::sim::Scenario scenario = zenith::sim::MakeScenario(name, frames, 11);
    for (bool calibrated : {false, true}) {
      zenith::detect::Detector detector;
      detector.SetMap(scenario.scene.map);
      if (calibrated) detector.SetCamera(scenario.camera);
      for (std::size_t i = 0; i < scenario.frames.size(); ++i) {
        const auto& f = scenario.frames[i];
        cv::Mat image =
            zenith::sim::Render(scenario.scene, scenario.camera, f.T_world_camera, f.render).image;
        for (int depth : {8, 16}) {
          cv::Mat input = image;
          if (depth == 16 && image.depth() == CV_8U) image.convertTo(input, CV_16U, 257.0);
          if (depth == 8 && image.depth() == CV_16U) image.convertTo(input, CV_8U, 1.0 / 257.0);
          const auto r = detector.Detect(input);
          std::printf(
              "frame %s %d calibrated %d depth %d: level %.17g background %.17g noise "
              "%.17g blobs %d dots %d groups %d overflow %d\n",
              name.c_str(), static_cast<int>(i), calibrated, depth, r.threshold.level_dn,
              r.threshold.background_dn, r.threshold.noise_dn, r.blob_count, r.dot_count,
              r.group_count, r.overflow);
          for (std::size_t t = 0; t < r.threshold.tile_level_dn.size(); ++t)
            std::printf("%d%c", r.threshold.tile_level_dn[t],
                        t + 1 == r.threshold.tile_level_dn.size() ? '\n' : ' ');
          for (const auto& d : r.landmarks) Print("landmark", d);
          for (const auto& d : r.unknown) Print("unknown", d);
          for (const auto& j : r.rejected)
            std::printf("rejected %.17g %.17g %s\n", j.center_px.x(), j.center_px.y(), j.reason);
          for (const auto& c : r.dot_candidates)
            std::printf("candidate %.17g %.17g %.17g\n", c.center_px.x(), c.center_px.y(),
                        c.diameter_px);
        }
      }
    }
  }
  return 0;
}

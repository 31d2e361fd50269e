// A GigE Vision camera on 127.0.0.1 that sees the simulated ceiling: Aravis's fake camera
// (ArvGvFakeCamera) whose fill pattern renders the map from a fixed robot pose, with
// fresh noise every frame. For end-to-end tests of the real acquisition path.
// usage: fake_ceiling_camera SERIAL MAP X Y YAW   (runs until killed; 512 x 512, f = 380 px)
#include <arv.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "fake_camera_fill.hpp"
#include "zenith/geometry/robot_config.hpp"
#include "zenith/sim/renderer.hpp"

namespace {

struct Ceiling {
  zenith::sim::Scene scene;
  zenith::CameraModel camera = zenith::MakeIdealCamera(512, 512, 380.0);
  Eigen::Isometry3d T_world_camera;
  std::vector<cv::Mat> frames;  // a few noise realisations, in turn
  int next = 0;
};

void Fill(ArvBuffer* buffer, void* data, guint32, guint32, ArvPixelFormat format) {
  auto* ceiling = static_cast<Ceiling*>(data);
  zenith::test::FillFakeCameraBuffer(buffer, format,
                                     ceiling->frames[ceiling->next++ % ceiling->frames.size()]);
}

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

}  // namespace

int main(int argc, char** argv) {
  if (argc != 6) {
    std::fprintf(stderr, "usage: fake_ceiling_camera SERIAL MAP X Y YAW\n");
    return 2;
  }
  Ceiling ceiling;
  ceiling.scene.map = zenith::LoadLandmarkMap(argv[2]);
  ceiling.T_world_camera =
      zenith::MakeBasePose(std::atof(argv[3]), std::atof(argv[4]), std::atof(argv[5])) *
      Eigen::Translation3d(0, 0, 0.3);  // config/robots/default.yaml's mount
  for (int i = 0; i < 4; ++i) {
    zenith::sim::RenderOptions o;
    o.seed = 100 + i;
    ceiling.frames.push_back(
        zenith::sim::Render(ceiling.scene, ceiling.camera, ceiling.T_world_camera, o).image);
  }
  ArvGvFakeCamera* fake = arv_gv_fake_camera_new("127.0.0.1", argv[1]);
  arv_fake_camera_set_fill_pattern(arv_gv_fake_camera_get_fake_camera(fake), Fill, &ceiling);
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  std::printf("fake ceiling camera %s on 127.0.0.1\n", argv[1]);
  std::fflush(stdout);
  while (!g_stop) g_usleep(50000);
  g_object_unref(fake);
  return 0;
}

// Writes the seed corpus of fuzz_messages (test/fuzz/corpus/messages/): one valid sample
// of each type it fuzzes, serialized as CDR the way a writer puts it on the wire, with the
// type's index first. Run once by hand when the types change:
//   build/fuzz/test/fuzz/write_seeds test/fuzz/corpus/messages SOURCE_DIR
#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsi/q_protocol.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "zenith/camera_model/camera_model.hpp"
#include "zenith/dds/types.hpp"
#include "zenith/landmark/landmark_map.hpp"
#include "zenith/messages/messages.hpp"

namespace {

void Write(const std::string& dir, int index, const char* name, const void* sample,
           const dds_topic_descriptor_t& descriptor) {
  dds_ostream_t out;
  dds_ostream_init(&out, 0, CDR_ENC_VERSION_1);
  dds_stream_write(&out, static_cast<const char*>(sample), descriptor.m_ops);
  std::ofstream file(dir + "/" + name, std::ios::binary);
  const char type = static_cast<char>(index);
  file.write(&type, 1);
  file.write(reinterpret_cast<const char*>(out.m_buffer), out.m_index);
  dds_ostream_fini(&out);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: write_seeds DIR SOURCE_DIR\n");
    return 2;
  }
  const std::string dir = argv[1], source = argv[2];
  namespace m = zenith::messages;
  const zenith::LandmarkMap map =
      zenith::LoadLandmarkMap(source + "/config/maps/demo_warehouse.yaml");
  m::MapMessage map_message(map, "demo_warehouse", 3, 0);
  Write(dir, 0, "landmark_map", &map_message.get(), zenith_msgs_msg_dds__LandmarkMap__desc);
  zenith::detect::Detection d;
  d.id = 38;
  d.type = "default";
  d.center_px = {320, 240};
  d.pitch_px = 20;
  d.dots = {{0, {300, 220}}, {3, {360, 220}}, {12, {300, 280}}, {5, {320, 240}}};
  m::ObservationsMessage observations({d}, 0, 7, "camera");
  Write(dir, 1, "observations", &observations.get(),
        zenith_msgs_msg_dds__LandmarkObservations__desc);
  const zenith::CameraModel camera =
      zenith::LoadCameraInfo(source + "/config/calibration/sim_640x480.yaml");
  m::CameraInfoMessage info(camera, camera.width_px, camera.height_px, 0, "camera");
  Write(dir, 4, "camera_info", &info.get(), sensor_msgs_msg_dds__CameraInfo__desc);
  return 0;
}

// Files: landmark map, camera_info and robot YAML round trips and rejections; atomic writes.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "zenith/camera_model/camera_model.hpp"
#include "zenith/geometry/robot_config.hpp"
#include "zenith/io/error.hpp"
#include "zenith/io/files.hpp"
#include "zenith/landmark/landmark_map.hpp"

namespace zenith {
namespace {

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("zenith_io_test_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

LandmarkMap SampleMap() {
  LandmarkMap map;
  map.reference_id = 530;
  map.landmark_types["led08"] = LandmarkType{0.08, 0.01, true};
  MapLandmark a;
  a.id = 530;
  a.z_m = 2.8;
  MapLandmark b;
  b.id = 1094;
  b.type = "led08";
  b.x_m = 1.5;
  b.y_m = -0.1 / 3.0;  // not representable in few digits
  b.z_m = 2.81;
  b.yaw_rad = 1.5707963267948966;
  b.roll_rad = 0.001;
  b.pitch_rad = -0.002;
  b.std_xy_m = 0.0012;
  b.std_yaw_rad = 0.0004;
  b.observations = 17;
  map.landmarks = {a, b};
  return map;
}

TEST(LandmarkMapFile, RoundTripsEveryFieldExactly) {
  const LandmarkMap map = SampleMap();
  const LandmarkMap back = ParseLandmarkMap(SerializeLandmarkMap(map), "round-trip");
  EXPECT_EQ(back.reference_id, map.reference_id);
  ASSERT_EQ(back.landmark_types.size(), 2u);
  EXPECT_EQ(back.landmark_types.at("led08").pitch_m, 0.08);
  EXPECT_TRUE(back.landmark_types.at("led08").mirrored);
  ASSERT_EQ(back.landmarks.size(), 2u);
  const MapLandmark& b = back.landmarks[1];
  const MapLandmark& e = map.landmarks[1];
  EXPECT_EQ(b.id, e.id);
  EXPECT_EQ(b.type, e.type);
  EXPECT_EQ(b.x_m, e.x_m);
  EXPECT_EQ(b.y_m, e.y_m);  // bit-exact
  EXPECT_EQ(b.z_m, e.z_m);
  EXPECT_EQ(b.yaw_rad, e.yaw_rad);
  EXPECT_EQ(b.roll_rad, e.roll_rad);
  EXPECT_EQ(b.pitch_rad, e.pitch_rad);
  EXPECT_EQ(b.std_xy_m, e.std_xy_m);
  EXPECT_EQ(b.std_yaw_rad, e.std_yaw_rad);
  EXPECT_EQ(b.observations, e.observations);
  EXPECT_EQ(SerializeLandmarkMap(back), SerializeLandmarkMap(map));
}

TEST(LandmarkMapFile, ReadsTheFormatsExample) {
  const LandmarkMap map = LoadLandmarkMap(ZENITH_SOURCE_DIR "/config/maps/example.yaml");
  EXPECT_EQ(map.reference_id, 530);
  EXPECT_EQ(map.landmarks.size(), 2u);
  EXPECT_NE(map.FindType("led08"), nullptr);
}

void ExpectRejected(const std::string& yaml, const std::string& words) {
  try {
    ParseLandmarkMap(yaml, "bad.yaml");
    FAIL() << "accepted: " << yaml;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

TEST(LandmarkMapFile, RejectsMalformedMapsWithFileLineAndKey) {
  const std::string head = "format: zenith-landmark-map/1\nlandmarks:\n";
  ExpectRejected("landmarks: []\n", "missing key 'format'");
  ExpectRejected("format: other/2\nlandmarks: []\n", "key 'format'");
  ExpectRejected("format: zenith-landmark-map/1\n", "missing key 'landmarks'");
  ExpectRejected(
      head +
          "  - {id: 530, x: 0, y: 0, z: 2.8, yaw: 0}\n  - {id: 530, x: 1, y: 0, z: 2.8, yaw: 0}\n",
      "duplicate landmark ID");
  ExpectRejected(
      head +
          "  - {id: 530, x: 0, y: 0, z: 2.8, yaw: 0}\n  - {id: 531, x: 1, y: 0, z: 2.8, yaw: 0}\n",
      "bad.yaml:4: key 'id'");  // 531 has corner bit 1
  ExpectRejected(head + "  - {id: 530, type: nope, x: 0, y: 0, z: 2.8, yaw: 0}\n",
                 "unknown landmark type");
  ExpectRejected(head + "  - {id: 530, x: .nan, y: 0, z: 2.8, yaw: 0}\n",
                 "key 'x': expected a finite number");
  ExpectRejected(head + "  - {id: 530, x: 0, y: 0, yaw: 0}\n", "missing key 'z'");
  ExpectRejected(head + "  - {id: 530, x: zero, y: 0, z: 1, yaw: 0}\n", "key 'x'");
  ExpectRejected("format: zenith-landmark-map/1\nreference_id: 2\nlandmarks: []\n",
                 "reference_id 2 is not in the map");
  ExpectRejected(
      "format: zenith-landmark-map/1\nlandmark_types:\n  t: {pitch_m: 0.01, dot_diameter_m: "
      "0.02}\nlandmarks: []\n",
      "smaller than pitch_m");
  ExpectRejected("format: [unclosed\n", "not valid YAML");
  ExpectRejected(
      "format: zenith-landmark-map/1\nlandmark_types:\n  [a]: {pitch_m: 0.05, dot_diameter_m: "
      "0.02}\nlandmarks: []\n",
      "a key must be a name");
  ExpectRejected("- just\n- a list\n", "expected a landmark map");
}

TEST(AtomicWrite, ReplacesWholeFilesAndLeavesNoTemporaries) {
  const std::string path = TempPath("atomic.txt");
  WriteFileAtomic(path, "old");
  WriteFileAtomic(path, "new contents");
  EXPECT_EQ(ReadFile(path), "new contents");
  for (const auto& entry :
       std::filesystem::directory_iterator(std::filesystem::path(path).parent_path())) {
    EXPECT_EQ(entry.path().string().find(path + ".tmp"), std::string::npos) << entry.path();
  }
  std::remove(path.c_str());
  EXPECT_THROW(WriteFileAtomic("/nonexistent-folder/x.yaml", "x"), InputError);
  EXPECT_THROW(ReadFile("/nonexistent-folder/x.yaml"), InputError);
}

// Files named in messages or configuration are read with a bound, and only if regular:
// /dev/zero once ran a localizer out of memory.
TEST(BoundedRead, RefusesDevicesPipesFoldersAndLargeFiles) {
  const auto refused = [](const std::string& path, std::size_t max, const std::string& words) {
    try {
      ReadFile(path, max);
      ADD_FAILURE() << path << " was read";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  refused("/dev/zero", kMaxReadFileBytes, "/dev/zero: not a regular file");
  refused("/tmp", kMaxReadFileBytes, "/tmp: not a regular file");
  const std::string fifo = TempPath("fifo");
  std::remove(fifo.c_str());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  refused(fifo, kMaxReadFileBytes, "not a regular file");  // and did not wait for a writer
  std::remove(fifo.c_str());
  const std::string big = TempPath("big.yaml");
  WriteFileAtomic(big, std::string(11, 'x'));
  refused(big, 10, "11 bytes, more than the 10 allowed");
  EXPECT_EQ(ReadFile(big, 11), std::string(11, 'x'));
  std::remove(big.c_str());
  EXPECT_THROW(LoadCameraInfo("/dev/zero"), InputError);
}

TEST(CameraInfoFile, RoundTripsAndReadsRosFiles) {
  CameraModel c = MakeIdealCamera(640, 480, 400.0);
  c.name = "ceiling_cam";
  c.distortion = {-0.21, 0.05, 0.001, -0.0005, 0.002, 0, 0, 0};
  const CameraModel back =
      ParseCameraInfo(SerializeCameraInfo(c, "rms_reprojection_error_px: 0.12\n"), "x");
  EXPECT_EQ(back.width_px, 640);
  EXPECT_EQ(back.fx_px, c.fx_px);
  EXPECT_EQ(back.cy_px, c.cy_px);
  EXPECT_EQ(back.distortion, c.distortion);
  EXPECT_EQ(back.name, "ceiling_cam");
  const CameraModel sample =
      LoadCameraInfo(ZENITH_SOURCE_DIR "/config/calibration/sim_640x480.yaml");
  EXPECT_EQ(sample.width_px, 640);
}

TEST(CameraInfoFile, RejectsBadFiles) {
  EXPECT_THROW(ParseCameraInfo("image_width: 640\n", "c.yaml"), InputError);
  const std::string good = SerializeCameraInfo(MakeIdealCamera(640, 480, 400.0));
  std::string bad = good;
  bad.replace(bad.find("rows: 1, cols: 5"), 16, "rows: 1, cols: 9");
  EXPECT_THROW(ParseCameraInfo(bad, "c.yaml"), InputError);
  bad = good;
  bad.replace(bad.find("plumb_bob"), 9, "fisheye99");
  EXPECT_THROW(ParseCameraInfo(bad, "c.yaml"), InputError);
  bad = good;
  bad.replace(bad.find("data: [400"), 10, "data: [-40");
  EXPECT_THROW(ParseCameraInfo(bad, "c.yaml"), InputError);
}

TEST(CameraModel, UndistortInvertsDistort) {
  CameraModel c = MakeIdealCamera(640, 480, 400.0);
  c.distortion = {-0.3, 0.1, 0.001, -0.002, -0.01, 0, 0, 0};
  for (double u = 0; u < 640; u += 80) {
    for (double v = 0; v < 480; v += 60) {
      const Eigen::Vector2d n = c.Undistort({u, v});
      const Eigen::Vector2d back = c.NormalizedToPixel(c.Distort(n));
      EXPECT_NEAR(back.x(), u, 1e-6);
      EXPECT_NEAR(back.y(), v, 1e-6);
    }
  }
}

TEST(RobotFile, RoundTrips) {
  const RobotConfig robot = ParseRobotConfig(
      "frame_id: base_link\ncamera_mount: {x: 0.1, y: -0.02, z: 0.3, roll: 0.01, pitch: -0.02, "
      "yaw: 1.5}\n",
      "r.yaml");
  const RobotConfig back = ParseRobotConfig(SerializeRobotConfig(robot), "r2.yaml");
  EXPECT_TRUE(back.T_base_camera.isApprox(robot.T_base_camera, 1e-12));
  EXPECT_THROW(ParseRobotConfig("frame_id: base_link\n", "r.yaml"), InputError);
}

}  // namespace
}  // namespace zenith

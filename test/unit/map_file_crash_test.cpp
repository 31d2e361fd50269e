// Crash safety of map files: a child process rewrites a map over and over and is killed
// with SIGKILL at random moments; the file must always be the old map or the new one.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <random>
#include <thread>

#include "zenith/io/files.hpp"
#include "zenith/landmark/landmark_map.hpp"

namespace zenith {
namespace {

LandmarkMap BigMap(double offset) {
  LandmarkMap map;
  const auto ids = SelectIds(400, 2);
  for (int id : ids) {
    MapLandmark l;
    l.id = id;
    l.x_m = offset + id * 0.001;
    l.y_m = -offset;
    l.z_m = 2.8;
    l.yaw_rad = 0.1;
    l.std_xy_m = 0.001;
    map.landmarks.push_back(l);
  }
  map.reference_id = ids.front();
  return map;
}

TEST(MapFileCrashSafety, SigkillDuringWritesLeavesOldOrNewMap) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("zenith_crash_" + std::to_string(::getpid()) + ".yaml"))
                               .string();
  const LandmarkMap a = BigMap(1.0), b = BigMap(2.0);
  const std::string text_a = SerializeLandmarkMap(a), text_b = SerializeLandmarkMap(b);
  SaveLandmarkMap(a, path);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> delay_us(0, 3000);
  int kills = 0;
  for (int round = 0; round < 60; ++round) {
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      for (int i = 0;; ++i) SaveLandmarkMap(i % 2 ? a : b, path);  // until killed
    }
    std::this_thread::sleep_for(std::chrono::microseconds(delay_us(rng)));  // the kill point
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    kills += WIFSIGNALED(status);
    const std::string now = ReadFile(path);
    ASSERT_TRUE(now == text_a || now == text_b)
        << "round " << round << ": a torn map of " << now.size() << " bytes";
    EXPECT_NO_THROW(LoadLandmarkMap(path));
  }
  EXPECT_EQ(kills, 60);
  // Temporary files of killed writers may remain (their names end in .tmp.XXXXXX); the map
  // itself is never one of them.
  for (const auto& entry :
       std::filesystem::directory_iterator(std::filesystem::temp_directory_path())) {
    if (entry.path().string().rfind(path + ".tmp.", 0) == 0) std::filesystem::remove(entry.path());
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace zenith

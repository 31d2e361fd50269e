// The Aravis frame source against real Aravis peers on loopback: Aravis's GigE Vision fake
// camera (in this process, its fill pattern rendering the simulated ceiling, and as the
// arv-fake-gv-camera-0.8 process for kill and restart), and Aravis's Fake interface.
#include <arv.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "fake_camera_fill.hpp"
#include "zenith/camera/aravis_source.hpp"
#include "zenith/detect/detector.hpp"
#include "zenith/geometry/robot_config.hpp"
#include "zenith/io/error.hpp"
#include "zenith/sim/renderer.hpp"

namespace zenith::camera {
namespace {

using Clock = std::chrono::steady_clock;
const std::string kMap = ZENITH_SOURCE_DIR "/config/maps/demo_warehouse.yaml";
constexpr int kRenders = 6;

// Pre-rendered ceiling frames at a few poses, 512 x 512 (the fake camera's default).
struct Renders {
  Renders() {
    scene.map = LoadLandmarkMap(kMap);
    camera = MakeIdealCamera(512, 512, 380.0);
    for (int i = 0; i < kRenders; ++i) {
      sim::RenderOptions o;
      o.seed = 10 + i;
      const Eigen::Isometry3d T_world_camera =
          MakeBasePose(1.5 + 0.1 * i, 1.4, 0.3 * i) * Eigen::Translation3d(0, 0, 0.3);
      auto frame = sim::Render(scene, camera, T_world_camera, o);
      frame.image.at<std::uint8_t>(0, 0) = static_cast<std::uint8_t>(i);  // which render
      images.push_back(frame.image);
      std::vector<int> ids;
      for (const auto& l : frame.landmarks)
        if (l.fully_visible) ids.push_back(l.id);
      visible.push_back(ids);
    }
  }
  sim::Scene scene;
  CameraModel camera;
  std::vector<cv::Mat> images;
  std::vector<std::vector<int>> visible;
};
const Renders& TheRenders() {
  static const Renders renders;
  return renders;
}

// ArvGvFakeCamera on 127.0.0.1 whose frames are the renders, in turn.
class FakeGvCamera {
 public:
  explicit FakeGvCamera(double lost_ratio = 0.0) {
    fake_ = ARV_GV_FAKE_CAMERA(g_object_new(ARV_TYPE_GV_FAKE_CAMERA, "interface-name", "127.0.0.1",
                                            "serial-number", "ZEN01", "gvsp-lost-ratio", lost_ratio,
                                            nullptr));
    arv_fake_camera_set_fill_pattern(arv_gv_fake_camera_get_fake_camera(fake_), &Fill, this);
  }
  ~FakeGvCamera() { g_object_unref(fake_); }
  bool running() { return arv_gv_fake_camera_is_running(fake_); }

 private:
  static void Fill(ArvBuffer* buffer, void* self, guint32, guint32, ArvPixelFormat format) {
    auto* me = static_cast<FakeGvCamera*>(self);
    test::FillFakeCameraBuffer(buffer, format, TheRenders().images[me->next_++ % kRenders]);
  }
  ArvGvFakeCamera* fake_;
  std::atomic<int> next_{0};
};

AravisOptions LoopbackOptions() {
  AravisOptions o;
  o.camera = "ZEN01";
  o.packet_size = 8192;  // loopback: large packets, as checked with Aravis 0.8.26
  o.frame_rate_hz = 25;
  return o;
}

// Frames with the render they show; a frame matching no render is corrupt.
int RenderIndex(const cv::Mat& image) {
  cv::Mat eight = image;
  if (image.type() == CV_16UC1) image.convertTo(eight, CV_8UC1, 1.0 / 256.0);
  const int i = eight.at<std::uint8_t>(0, 0);
  if (i >= kRenders) return -1;
  return cv::norm(eight, TheRenders().images[i], cv::NORM_INF) == 0 ? i : -1;
}

class AravisGv : public ::testing::Test {
 protected:
  void SetUp() override { TheRenders(); }
};

TEST_F(AravisGv, StreamsCompleteFramesThatCarryLandmarks) {
  FakeGvCamera fake;
  AravisSource source(LoopbackOptions());
  detect::Detector detector;
  detector.SetMap(TheRenders().scene.map);
  int frames = 0, matched = 0, detected_right = 0;
  std::int64_t last_device_ns = -1;
  const auto end = Clock::now() + std::chrono::seconds(20);
  while (frames < 30 && Clock::now() < end) {
    auto frame = source.Next();
    if (!frame) continue;
    ++frames;
    ASSERT_EQ(frame->image.type(), CV_8UC1);
    EXPECT_GT(frame->host_time_ns, 0);
    EXPECT_GT(frame->device_time_ns, last_device_ns);
    last_device_ns = frame->device_time_ns;
    const int i = RenderIndex(frame->image);
    if (i < 0) continue;
    ++matched;
    std::vector<int> ids;
    for (const auto& d : detector.Detect(frame->image).landmarks) ids.push_back(d.id);
    std::sort(ids.begin(), ids.end());
    std::vector<int> want = TheRenders().visible[i];
    std::sort(want.begin(), want.end());
    if (!want.empty() && std::includes(ids.begin(), ids.end(), want.begin(), want.end()))
      ++detected_right;
  }
  EXPECT_EQ(frames, 30);
  EXPECT_EQ(matched, frames) << "every frame passed on is intact";
  EXPECT_GE(detected_right, frames * 9 / 10);
  const StreamStatistics s = source.Statistics();
  EXPECT_TRUE(s.connected);
  EXPECT_EQ(s.completed, 30u);
  std::cout << "completed " << s.completed << ", failed " << s.failed << ", underruns "
            << s.underruns << ", resent " << s.resent << ", missing " << s.missing << "\n";
}

TEST_F(AravisGv, Mono16GivesSixteenBitFrames) {
  FakeGvCamera fake;
  AravisOptions o = LoopbackOptions();
  o.pixel_format = "Mono16";
  AravisSource source(o);
  std::optional<Frame> frame;
  const auto end = Clock::now() + std::chrono::seconds(10);
  while (!frame && Clock::now() < end) frame = source.Next();
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->image.type(), CV_16UC1);
  EXPECT_GE(RenderIndex(frame->image), 0);
}

TEST_F(AravisGv, RejectedFeatureValueNamesFeatureAndRange) {
  FakeGvCamera fake;
  AravisOptions o = LoopbackOptions();
  o.exposure_us = 1e12;
  try {
    AravisSource source(o);
    // Some cameras clamp instead of refusing; the fake camera refuses.
    FAIL() << "exposure 1e12 us accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("ExposureTime"), std::string::npos) << what;
    EXPECT_NE(what.find("allowed 10 to 1e+07"), std::string::npos) << what;
  }
  o = LoopbackOptions();
  o.pixel_format = "Mono12";  // not offered by the fake camera
  try {
    AravisSource source(o);
    FAIL() << "Mono12 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("PixelFormat"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("Mono16"), std::string::npos) << e.what();
  }
}

TEST_F(AravisGv, UnknownCameraListsTheCamerasSeen) {
  FakeGvCamera fake;
  AravisOptions o = LoopbackOptions();
  o.camera = "no-such-camera";
  try {
    AravisSource source(o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not found"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("ZEN01"), std::string::npos) << e.what();
  }
}

TEST_F(AravisGv, PacketLossIsResentAndNoCorruptFramePassesOn) {
  FakeGvCamera fake(0.02);  // 2 % of GVSP packets dropped by the camera
  AravisSource source(LoopbackOptions());
  int frames = 0, corrupt = 0;
  const auto end = Clock::now() + std::chrono::seconds(20);
  while (frames < 40 && Clock::now() < end) {
    auto frame = source.Next();
    if (!frame) continue;
    ++frames;
    if (RenderIndex(frame->image) < 0) ++corrupt;
  }
  const StreamStatistics s = source.Statistics();
  std::cout << "2 % loss: frames " << frames << ", resend requests " << s.resend_requests
            << ", resent " << s.resent << ", missing packets " << s.missing
            << ", incomplete frames dropped " << s.failed << "\n";
  EXPECT_GE(frames, 30);
  EXPECT_EQ(corrupt, 0) << "an incomplete frame was passed on";
  EXPECT_GT(s.missing, 0u);
  EXPECT_GT(s.resend_requests, 0u);  // asked for; Aravis 0.8.26's fake camera does not
                                     // answer resend requests ("Unknown command"), so
                                     // s.resent stays 0 here, unlike with real cameras
  EXPECT_GT(s.failed, 0u);
}

// The arv-fake-gv-camera-0.8 process, killed mid-stream and started again.
pid_t StartFakeCameraProcess() {
  const pid_t pid = fork();
  if (pid == 0) {
    freopen("/dev/null", "w", stdout);
    freopen("/dev/null", "w", stderr);
    execlp("arv-fake-gv-camera-0.8", "arv-fake-gv-camera-0.8", "-i", "127.0.0.1", "-s", "ZEN02",
           static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

// Kills the process when the test ends, however it ends.
struct KillOnExit {
  pid_t& pid;
  ~KillOnExit() {
    if (pid > 0) {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
  }
};

TEST_F(AravisGv, ResumesWithinThreeSecondsWhenTheCameraComesBack) {
  pid_t camera = StartFakeCameraProcess();
  const KillOnExit guard{camera};
  AravisOptions o = LoopbackOptions();
  o.camera = "ZEN02";
  o.frame_timeout_s = 0.5;
  std::unique_ptr<AravisSource> source;
  const auto open_end = Clock::now() + std::chrono::seconds(10);
  while (!source && Clock::now() < open_end) {
    try {
      source = std::make_unique<AravisSource>(o);
    } catch (const InputError&) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the process is starting
    }
  }
  ASSERT_TRUE(source);
  int frames = 0;
  auto end = Clock::now() + std::chrono::seconds(10);
  while (frames < 5 && Clock::now() < end) frames += source->Next() ? 1 : 0;
  ASSERT_EQ(frames, 5);

  kill(camera, SIGKILL);
  waitpid(camera, nullptr, 0);
  camera = 0;
  // Lost: Next() never blocks for long and never throws. Frames completed before the
  // kill may still come out of the pool, at most one per buffer; then nothing.
  end = Clock::now() + std::chrono::seconds(5);
  int after_kill = 0;
  while (source->Statistics().connected && Clock::now() < end) after_kill += source->Next() ? 1 : 0;
  EXPECT_LE(after_kill, o.buffers);
  EXPECT_FALSE(source->Statistics().connected);
  for (int i = 0; i < 5; ++i) source->Next();  // a few failed attempts, backing off

  camera = StartFakeCameraProcess();
  const auto restarted = Clock::now();
  std::optional<Frame> frame;
  end = restarted + std::chrono::seconds(10);
  while (!frame && Clock::now() < end) frame = source->Next();
  const double resumed_s = std::chrono::duration<double>(Clock::now() - restarted).count();
  ASSERT_TRUE(frame);
  std::cout << "acquisition resumed " << resumed_s << " s after the camera restarted\n";
  EXPECT_LT(resumed_s, 3.0);
  EXPECT_GE(source->Statistics().reconnects, 1u);
}

TEST(AravisFakeInterface, StreamsFromTheInProcessFakeCamera) {
  arv_enable_interface("Fake");
  AravisOptions o;
  o.camera = "Fake_1";
  o.frame_rate_hz = 50;
  AravisSource source(o);
  int frames = 0;
  const auto end = Clock::now() + std::chrono::seconds(10);
  while (frames < 5 && Clock::now() < end) {
    if (auto f = source.Next()) {
      EXPECT_EQ(f->image.type(), CV_8UC1);
      EXPECT_GT(f->image.cols, 0);
      ++frames;
    }
  }
  EXPECT_EQ(frames, 5);
}

TEST(AravisOptionsYaml, ParsesEveryKeyAndNamesMistakes) {
  const AravisOptions o = ParseAravisOptions(
      "aravis:\n  camera: GV01\n  pixel_format: Mono12\n  region: [0, 0, 640, 480]\n"
      "  binning: 2\n  exposure_us: 500\n  gain: 3\n  frame_rate_hz: 60\n  trigger_mode: On\n"
      "  trigger_source: Line0\n  strobe: {line: Line1, source: ExposureActive}\n"
      "  features: [{GevSCPD: 1000}]\n  packet_size: 8192\n",
      "cam.yaml");
  EXPECT_EQ(o.camera, "GV01");
  EXPECT_EQ(o.pixel_format, "Mono12");
  EXPECT_EQ((*o.region)[2], 640);
  EXPECT_EQ(*o.binning, 2);
  EXPECT_EQ(o.strobe->line, "Line1");
  EXPECT_EQ(o.strobe->mode, "Output");
  ASSERT_EQ(o.features.size(), 1u);
  EXPECT_EQ(o.features[0].first, "GevSCPD");
  const auto error_of = [](const std::string& yaml) {
    try {
      ParseAravisOptions(yaml, "cam.yaml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  EXPECT_NE(error_of("exposure: 5").find("cam.yaml:1: exposure: unknown key"), std::string::npos);
  EXPECT_NE(error_of("pixel_format: RGB8").find("pixel_format: expected Mono8"), std::string::npos);
  EXPECT_NE(error_of("region: [1, 2]").find("expected [x, y, width, height]"), std::string::npos);
  EXPECT_NE(error_of("gain: loud").find("gain: wrong type"), std::string::npos);
  EXPECT_NE(error_of("trigger_mode: On").find("trigger_source"), std::string::npos);
  // Found by fuzz_yaml: documents that are not mappings, keys that are not names.
  EXPECT_NE(error_of("- a list").find("cam.yaml: expected a mapping"), std::string::npos);
  EXPECT_NE(error_of("just text").find("cam.yaml: expected a mapping"), std::string::npos);
  EXPECT_NE(error_of("[a, b]: 1").find("a key must be a name"), std::string::npos);
}

}  // namespace
}  // namespace zenith::camera

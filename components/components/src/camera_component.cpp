// CameraComponent: a frame source (simulated camera or image files) on a clock. Frames go
// to the in-process channel (no copies) and, rate-limited, to the Image topic for other
// processes; a simulated camera also publishes the true pose (ground truth).
#include <glob.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <iomanip>
#include <mutex>
#include <sstream>
#include <thread>

#include "ros_image_source.hpp"
#include "zenith/camera/aravis_source.hpp"
#include "zenith/camera/image_file_source.hpp"
#include "zenith/camera/simulated_camera.hpp"
#include "zenith/geometry/pose.hpp"
#include "zenith/io/error.hpp"
#include "zenith/io/files.hpp"
#include "zenith/messages/messages.hpp"
#include "zenith/messages/topics.hpp"
#include "zenith/runtime/component.hpp"
#include "zenith/runtime/worker.hpp"

namespace zenith::components {

namespace {

// CPU time of the calling thread: what publishing costs, whatever else the machine runs.
std::int64_t ThreadCpuNs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return std::int64_t{t.tv_sec} * 1000000000 + t.tv_nsec;
}

std::vector<std::string> Glob(const std::string& pattern) {
  glob_t matches{};
  std::vector<std::string> paths;
  if (glob(pattern.c_str(), 0, nullptr, &matches) == 0) {
    for (std::size_t i = 0; i < matches.gl_pathc; ++i) paths.emplace_back(matches.gl_pathv[i]);
  }
  globfree(&matches);
  return paths;
}

}  // namespace

class CameraComponent final : public runtime::Component {
 public:
  explicit CameraComponent(std::string name) : Component(std::move(name)) {
    auto& p = parameters();
    p.Declare(runtime::ParameterSpec(
                  "source", std::string("sim"),
                  "aravis (GigE Vision / USB3 Vision camera), ros2 (a ROS 2 camera driver's "
                  "sensor_msgs/Image topic), sim (simulated ceiling camera) or files")
                  .OneOf({"aravis", "ros2", "sim", "files"}));
    // ros2
    p.Declare({"ros_input_topic", std::string("camera/image_raw"),
               "source ros2: the driver's image topic, ROS 2 name (relative names are in the "
               "robot's namespace)"});
    p.Declare({"ros_camera_info_topic", std::string(""),
               "source ros2: the driver's sensor_msgs/CameraInfo topic (empty: camera_info beside "
               "ros_input_topic, as ROS 2 drivers name it)"});
    p.Declare({"ros_input_reliable", false,
               "source ros2: ask for reliable delivery instead of the sensor-data QoS (best "
               "effort matches every driver)"});
    // aravis
    p.Declare({"camera", std::string(""),
               "source aravis: Aravis id, serial number or IP address (empty: the first camera)"});
    p.Declare({"camera_config", std::string(""),
               "source aravis: YAML with the GenICam settings (pixel format, region, exposure, "
               "gain, frame rate, trigger, strobe line, stream tuning)"});
    p.Declare({"frame_rate_hz", 30.0, "frames per second; 0 = as fast as the source gives them",
               0.0, 1000.0});
    p.Declare({"channel", std::string("frames"), "in-process channel the frames go to"});
    p.Declare({"camera_frame", std::string("camera"), "frame_id of the images"});
    p.Declare({"publish_images", false, "also publish frames on rt/<ns>/zenith/image"});
    p.Declare({"image_rate_hz", 5.0, "at most this many images per second over DDS", 0.1, 1000.0});
    p.Declare({"ros_image_rate_hz", 5.0,
               "rt/<ns>/camera/image_raw (sensor_msgs/Image) and camera/camera_info at most this "
               "often; 0: off",
               0.0, 1000.0});
    p.Declare({"ros_image_reliable", false,
               "camera/image_raw reliable instead of ROS 2's sensor-data QoS (best effort)"});
    // files
    p.Declare({"files", std::string(""), "source files: a glob pattern of images"});
    p.Declare({"repeat", false, "start again at the end (files, sim)"});
    // sim
    p.Declare({"map", std::string(""), "source sim: the landmark map of the simulated ceiling"});
    p.Declare({"calibration", std::string(""),
               "camera_info YAML: what camera/camera_info publishes, and the simulated camera "
               "(empty: uncalibrated; sim: 640x480, f = 400 px)"});
    p.Declare({"robot", std::string(""), "source sim: robot file with the camera mount"});
    p.Declare(runtime::ParameterSpec("trajectory", std::string("loop"),
                                     "source sim: loop or lawnmower over the map, or waypoints")
                  .OneOf({"loop", "lawnmower", "waypoints"}));
    p.Declare({"waypoints", std::string(""),
               "source sim, trajectory waypoints: 'x y yaw_deg; ...' (metres, degrees)"});
    p.Declare({"dwell_s", 3.0, "source sim, trajectory waypoints: seconds at each", 0.01, 3600.0});
    p.Declare({"laps", std::int64_t{1}, "source sim: laps of the loop", 1.0, 1000.0});
    p.Declare({"speed_mps", 0.5, "source sim: robot speed", 0.01, 5.0});
    p.Declare({"noise_dn", 2.0, "source sim: read noise (8-bit DN)", 0.0, 50.0});
    p.Declare({"lamps", true, "source sim: fluorescent tubes between the landmarks"});
    p.Declare({"seed", std::int64_t{1}, "source sim: random seed", 0.0, 1e12});
  }

  std::string Fault() const override { return worker_.error(); }
  runtime::StatusReport Status() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    runtime::StatusReport s(source_description_);
    s.Set("frames", frames_)
        .Set("images_sent", images_sent_)
        .Set("ros_images_sent", ros_images_sent_)
        .Set("unreadable", read_errors_)
        .Set("source_ended", ended_);
    if (ros_images_sent_ > 0)
      s.Set("ros_image_cpu_ms",
            1e-6 * static_cast<double>(ros_image_cpu_ns_) / static_cast<double>(ros_images_sent_));
    if (ended_) s.Raise(runtime::StatusReport::Level::kWarn, "source ended");
    if (aravis_) {
      const camera::StreamStatistics a = aravis_->Statistics();
      if (!a.connected) s.Raise(runtime::StatusReport::Level::kWarn, "camera disconnected");
      s.Set("stream_connected", a.connected)
          .Set("stream_completed", a.completed)
          .Set("stream_failed", a.failed)
          .Set("stream_underruns", a.underruns)
          .Set("stream_resent", a.resent)
          .Set("stream_missing_packets", a.missing)
          .Set("stream_reconnects", a.reconnects)
          .SetIfAny("stream_last_error", a.last_error);
    }
    return s;
  }

 protected:
  bool ValidateParameters(std::string* why) const override {
    const auto source = parameters().Get<std::string>("source");
    if (source == "ros2" && parameters().Get<std::string>("ros_input_topic").empty()) {
      *why = "parameter 'ros_input_topic': source ros2 needs the driver's image topic";
      return false;
    }
    if (source == "sim" && parameters().Get<std::string>("map").empty()) {
      *why = "parameter 'map': source sim needs the landmark map of the simulated ceiling";
      return false;
    }
    if (source == "files" && parameters().Get<std::string>("files").empty()) {
      *why = "parameter 'files': source files needs a glob pattern";
      return false;
    }
    return true;
  }

  runtime::Result OnConfigure(std::string* why) override {
    const auto& p = parameters();
    channel_ = context().channels->Get<camera::Frame>(p.Get<std::string>("channel"));
    images_.emplace(participant(),
                    dds::RosTopicName(context().ros_namespace, messages::topics::kImage),
                    dds::QosProfile::kImage);
    truth_.emplace(participant(),
                   dds::RosTopicName(context().ros_namespace, messages::topics::kGroundTruth),
                   dds::QosProfile::kState);
    // From a ROS 2 driver, the images are on the driver's topics already (and ours would
    // come back in).
    if (p.Get<double>("ros_image_rate_hz") > 0 && p.Get<std::string>("source") != "ros2") {
      ros_images_.emplace(participant(),
                          dds::RosTopicName(context().ros_namespace, messages::topics::kRosImage),
                          p.Get<bool>("ros_image_reliable") ? dds::QosProfile::kSensorDataReliable
                                                            : dds::QosProfile::kSensorData);
    }
    // The camera model, transient-local, even without images: the mapper takes each
    // robot's camera from it. From a ROS 2 driver, the driver's model, unless the driver
    // publishes it on that topic itself.
    const std::string camera_info_topic =
        dds::RosTopicName(context().ros_namespace, messages::topics::kCameraInfo);
    if (p.Get<std::string>("source") != "ros2" || DriverCameraInfoTopic() != camera_info_topic) {
      camera_infos_.emplace(participant(), camera_info_topic, dds::QosProfile::kLatched);
    }
    camera_model_.reset();
    try {
      const auto calibration = p.Get<std::string>("calibration");
      if (!calibration.empty()) {
        camera_model_ = LoadCameraInfo(calibration);
      } else if (p.Get<std::string>("source") == "sim") {
        camera_model_ = sim::MakeDefaultSimCamera();
      }
    } catch (const InputError& e) {
      *why = e.what();
      return runtime::Result::kFailure;
    }
    return runtime::Result::kSuccess;
  }

  runtime::Result OnActivate(std::string* why) override {
    const auto& p = parameters();
    try {
      source_ = MakeSource();
    } catch (const InputError& e) {
      *why = e.what();
      return runtime::Result::kFailure;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      source_description_ = source_->Describe();
      ended_ = false;
    }
    // A camera (or a ROS 2 driver) paces itself; replayed and simulated sources run on our
    // clock.
    const double rate =
        aravis_ || p.Get<std::string>("source") == "ros2" ? 0.0 : p.Get<double>("frame_rate_hz");
    Outputs outputs;
    outputs.image_rate_hz = p.Get<double>("image_rate_hz");
    outputs.publish_images = p.Get<bool>("publish_images");
    outputs.ros_image_rate_hz = p.Get<double>("ros_image_rate_hz");
    outputs.camera_frame = p.Get<std::string>("camera_frame");
    if (camera_infos_ && camera_model_) {
      messages::CameraInfoMessage info(camera_model_, camera_model_->width_px,
                                       camera_model_->height_px, messages::NowNs(),
                                       outputs.camera_frame);
      camera_infos_->Write(info.get());
    }
    worker_.Start([this, rate, outputs](const auto& stop) { Run(stop, rate, outputs); });
    return runtime::Result::kSuccess;
  }

  runtime::Result OnDeactivate(std::string*) override {
    worker_.Stop();
    std::lock_guard<std::mutex> lock(mutex_);
    aravis_ = nullptr;
    ros_source_ = nullptr;
    driver_camera_changes_ = 0;
    source_.reset();
    return runtime::Result::kSuccess;
  }

  runtime::Result OnCleanup(std::string*) override {
    images_.reset();
    truth_.reset();
    ros_images_.reset();
    camera_infos_.reset();
    channel_.reset();
    return runtime::Result::kSuccess;
  }

  runtime::Result OnShutdown(std::string* why) override {
    OnDeactivate(why);
    return OnCleanup(why);
  }

 private:
  std::unique_ptr<camera::FrameSource> MakeSource() {
    const auto& p = parameters();
    if (p.Get<std::string>("source") == "aravis") {
      const auto config = p.Get<std::string>("camera_config");
      camera::AravisOptions options = config.empty()
                                          ? camera::AravisOptions{}
                                          : camera::ParseAravisOptions(ReadFile(config), config);
      if (!p.Get<std::string>("camera").empty()) options.camera = p.Get<std::string>("camera");
      // The camera paces itself: frame_rate_hz sets its AcquisitionFrameRate.
      if (p.Get<double>("frame_rate_hz") > 0 && !options.frame_rate_hz)
        options.frame_rate_hz = p.Get<double>("frame_rate_hz");
      auto source = std::make_unique<camera::AravisSource>(options);
      aravis_ = source.get();
      return source;
    }
    aravis_ = nullptr;
    if (p.Get<std::string>("source") == "ros2") {
      auto source = std::make_unique<RosImageSource>(
          participant(), DdsTopic(p.Get<std::string>("ros_input_topic")),
          p.Get<bool>("ros_input_reliable"), DriverCameraInfoTopic());
      ros_source_ = source.get();
      return source;
    }
    ros_source_ = nullptr;
    if (p.Get<std::string>("source") == "files") {
      const auto pattern = p.Get<std::string>("files");
      auto paths = Glob(pattern);
      if (paths.empty()) throw InputError("parameter 'files': no file matches '" + pattern + "'");
      return std::make_unique<camera::ImageFileSource>(std::move(paths), p.Get<bool>("repeat"));
    }
    camera::SimulatedCameraOptions sim;
    sim.scene.map = LoadLandmarkMap(p.Get<std::string>("map"));
    sim.camera = *camera_model_;  // set for sim in configure
    sim.robot = LoadRobotConfigOrDefault(p.Get<std::string>("robot"));
    if (p.Get<bool>("lamps")) sim::AddLampsBesideLandmarks(&sim.scene);
    const double rate = p.Get<double>("frame_rate_hz");
    if (p.Get<std::string>("trajectory") == "loop") {
      sim::LoopOptions loop = sim::LoopOverMap(sim.scene.map);
      loop.speed_mps = p.Get<double>("speed_mps");
      loop.frame_rate_hz = rate > 0 ? rate : 30.0;
      loop.laps = static_cast<int>(p.Get<std::int64_t>("laps"));
      sim.trajectory = sim::LoopTrajectory(loop);
    } else if (p.Get<std::string>("trajectory") == "waypoints") {
      sim.trajectory = sim::WaypointTrajectory(sim::ParseWaypoints(p.Get<std::string>("waypoints")),
                                               p.Get<double>("dwell_s"), rate > 0 ? rate : 30.0);
    } else {
      sim::LawnmowerOptions mower = sim::LawnmowerOverMap(sim.scene.map);
      mower.speed_mps = p.Get<double>("speed_mps");
      mower.frame_rate_hz = rate > 0 ? rate : 30.0;
      sim.trajectory = sim::LawnmowerTrajectory(mower);
    }
    sim.render.read_noise_dn = p.Get<double>("noise_dn");
    sim.render.seed = static_cast<std::uint64_t>(p.Get<std::int64_t>("seed"));
    sim.repeat = p.Get<bool>("repeat");
    return std::make_unique<camera::SimulatedCamera>(std::move(sim));
  }

  // A ROS 2 name as a DDS topic: relative names are in the robot's namespace.
  std::string DdsTopic(const std::string& ros_name) const {
    return !ros_name.empty() && ros_name.front() == '/'
               ? dds::RosTopicName("", ros_name.substr(1))
               : dds::RosTopicName(context().ros_namespace, ros_name);
  }
  // The driver's camera_info: the parameter, or beside its image topic.
  std::string DriverCameraInfoTopic() const {
    std::string name = parameters().Get<std::string>("ros_camera_info_topic");
    if (name.empty()) {
      name = parameters().Get<std::string>("ros_input_topic");
      const auto slash = name.rfind('/');
      name =
          (slash == std::string::npos ? std::string() : name.substr(0, slash + 1)) + "camera_info";
    }
    return DdsTopic(name);
  }

  // What goes out over DDS besides the in-process frames.
  struct Outputs {
    bool publish_images = false;  // zenith/image
    double image_rate_hz = 5.0;
    double ros_image_rate_hz = 0.0;  // camera/image_raw + camera/camera_info; 0: off
    std::string camera_frame;
  };

  void Run(const std::atomic<bool>& stop, double rate_hz, const Outputs& outputs) {
    using Clock = std::chrono::steady_clock;
    const auto period_of = [](double hz) {
      return hz > 0 ? std::chrono::duration_cast<Clock::duration>(
                          std::chrono::duration<double>(1.0 / hz))
                    : Clock::duration::zero();
    };
    const auto period = period_of(rate_hz);
    const auto image_period = period_of(outputs.image_rate_hz);
    const auto ros_image_period = period_of(outputs.ros_image_rate_hz);
    const std::string& camera_frame = outputs.camera_frame;
    auto next_frame = Clock::now();
    auto next_image = Clock::now();
    auto next_ros_image = Clock::now();
    while (!stop) {
      if (period.count() > 0) {
        std::this_thread::sleep_until(next_frame);
        next_frame += period;
        // Fell far behind (a slow source): do not try to catch up with a burst.
        if (Clock::now() > next_frame + 2 * period) next_frame = Clock::now();
      }
      std::optional<camera::Frame> frame;
      try {
        frame = source_->Next();
      } catch (const InputError& e) {
        std::lock_guard<std::mutex> lock(mutex_);
        ++read_errors_;
        continue;
      }
      if (!frame && !source_->Ended()) continue;  // a live camera between frames
      if (!frame) {
        {
          std::lock_guard<std::mutex> lock(mutex_);
          ended_ = true;
        }
        while (!stop) std::this_thread::sleep_for(std::chrono::milliseconds(20));
        return;
      }
      if (ros_source_) TakeDriverCamera(camera_frame);
      auto shared = std::make_shared<const camera::Frame>(std::move(*frame));
      channel_->Publish(shared);
      if (shared->T_world_base_truth) PublishTruth(*shared);
      if (ros_images_ && Clock::now() >= next_ros_image) {
        next_ros_image = Clock::now() + ros_image_period;
        PublishRosImage(*shared, camera_frame);
      }
      if (outputs.publish_images && Clock::now() >= next_image) {
        next_image = Clock::now() + image_period;
        messages::ImageMessage image(shared->image, shared->sequence, shared->device_time_ns,
                                     shared->host_time_ns, camera_frame);
        images_->Write(image.get());
        std::lock_guard<std::mutex> lock(mutex_);
        ++images_sent_;
      }
      std::lock_guard<std::mutex> lock(mutex_);
      ++frames_;
    }
  }

  // A new camera model from the ROS 2 driver: ours from now on, and on our camera_info.
  void TakeDriverCamera(const std::string& camera_frame) {
    std::uint64_t changes = 0;
    const auto camera = ros_source_->Camera(&changes);
    if (!camera || changes == driver_camera_changes_) return;
    driver_camera_changes_ = changes;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      camera_model_ = camera;
    }
    if (camera_infos_) {
      messages::CameraInfoMessage info(camera, camera->width_px, camera->height_px,
                                       messages::NowNs(), camera_frame);
      camera_infos_->Write(info.get());
    }
  }

  // camera/image_raw and camera/camera_info, same stamp and frame, as ROS 2 drivers do.
  void PublishRosImage(const camera::Frame& frame, const std::string& camera_frame) {
    const std::int64_t cpu_start_ns = ThreadCpuNs();
    try {
      messages::RosImageMessage image(frame.image, frame.host_time_ns, camera_frame);
      messages::CameraInfoMessage info(camera_model_, frame.image.cols, frame.image.rows,
                                       frame.host_time_ns, camera_frame);
      camera_infos_->Write(info.get());
      ros_images_->Write(image.get());
      std::lock_guard<std::mutex> lock(mutex_);
      ++ros_images_sent_;
      ros_image_cpu_ns_ += ThreadCpuNs() - cpu_start_ns;
    } catch (const InputError& e) {  // a pixel format ROS images do not carry
      std::lock_guard<std::mutex> lock(mutex_);
      ++read_errors_;
    }
  }

  void PublishTruth(const camera::Frame& frame) {
    localize::RobotPose truth;
    truth.time_ns = frame.host_time_ns;
    truth.T_world_base = *frame.T_world_base_truth;
    truth.x_m = truth.T_world_base.translation().x();
    truth.y_m = truth.T_world_base.translation().y();
    truth.yaw_rad = RollPitchYawFromRotation(truth.T_world_base.linear()).z();
    messages::PoseMessage message(truth, {}, 0);
    truth_->Write(message.get());
  }

  std::shared_ptr<runtime::Channel<camera::Frame>> channel_;
  std::optional<dds::Publisher<zenith_msgs_msg_dds__Image_>> images_;
  std::optional<dds::Publisher<zenith_msgs_msg_dds__Pose_>> truth_;
  std::optional<dds::Publisher<sensor_msgs_msg_dds__Image_>> ros_images_;
  std::optional<dds::Publisher<sensor_msgs_msg_dds__CameraInfo_>> camera_infos_;
  std::optional<CameraModel> camera_model_;  // for camera_info; none: uncalibrated
  RosImageSource* ros_source_ = nullptr;     // source_, when it is a ROS 2 driver
  std::uint64_t driver_camera_changes_ = 0;  // the driver's models taken
  std::unique_ptr<camera::FrameSource> source_;
  camera::AravisSource* aravis_ = nullptr;  // source_, when it is a camera
  mutable std::mutex mutex_;
  std::string source_description_ = "no source";
  std::uint64_t frames_ = 0, images_sent_ = 0, ros_images_sent_ = 0, read_errors_ = 0;
  std::int64_t ros_image_cpu_ns_ = 0;  // converting and writing image_raw + camera_info
  bool ended_ = false;
  // Last, so that it is destroyed first: a component destroyed while active joins its
  // thread before the members the thread uses go.
  runtime::Worker worker_;
};

}  // namespace zenith::components

ZENITH_REGISTER_COMPONENT(zenith::components::CameraComponent, "zenith::CameraComponent")

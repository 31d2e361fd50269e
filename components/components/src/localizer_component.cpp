// LocalizerComponent: detection and localization on every frame. Publishes our Pose, the
// ROS 2 PoseWithCovarianceStamped and tf (map -> base_link), and the frame's landmark
// observations (the mapper's input), and hands every frame's outcome to components in its
// container (results_channel: the StarGazer emulator). Takes a new LandmarkMap from DDS, or a new
// calibration, between two frames: no frame is dropped for it.
#include <algorithm>
#include <chrono>
#include <mutex>
#include <sstream>

#include "frame_input.hpp"
#include "localization_output.hpp"
#include "zenith/detect/debug_overlay.hpp"
#include "zenith/io/error.hpp"
#include "zenith/localize/predicted_search.hpp"
#include "zenith/map/map_update.hpp"
#include "zenith/messages/messages.hpp"
#include "zenith/messages/topics.hpp"
#include "zenith/runtime/component.hpp"
#include "zenith/runtime/worker.hpp"

namespace zenith::components {

namespace {

// The last 1000 values of a measure (latency, error), for its quantiles.
class RecentValues {
 public:
  void Add(double value) {
    if (values_.size() < kSize) {
      values_.push_back(value);
    } else {
      values_[next_] = value;
    }
    next_ = (next_ + 1) % kSize;
  }
  double Quantile(double q) const {
    if (values_.empty()) return 0.0;
    std::vector<double> sorted = values_;
    const std::size_t k = std::min(sorted.size() - 1, static_cast<std::size_t>(q * sorted.size()));
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(k), sorted.end());
    return sorted[k];
  }

 private:
  static constexpr std::size_t kSize = 1000;
  std::vector<double> values_;
  std::size_t next_ = 0;
};

}  // namespace

class LocalizerComponent final : public runtime::Component {
 public:
  explicit LocalizerComponent(std::string name) : Component(std::move(name)) {
    auto& p = parameters();
    p.Declare({"calibration", std::string(""), "camera_info YAML of the camera (required)"});
    p.Declare({"map", std::string(""),
               "landmark map file; empty: wait for the map on rt/zenith/landmark_map"});
    p.Declare({"follow_map_topic", true, "switch to every new map published on the map topic"});
    p.Declare(
        {"robot", std::string(""), "robot file with the camera mount (empty: at base origin)"});
    p.Declare(runtime::ParameterSpec(
                  "frames", std::string("channel"),
                  "channel (in-process from a CameraComponent) or dds (rt/<ns>/zenith/image)")
                  .OneOf({"channel", "dds"}));
    p.Declare({"channel", std::string("frames"), "in-process channel to read frames from"});
    p.Declare({"results_channel", std::string("localization"),
               "in-process channel for each frame's pose and map (the StarGazer emulator's "
               "input); empty: none"});
    p.Declare({"map_frame", std::string("map"), "frame_id of poses"});
    p.Declare({"base_frame", std::string("base_link"), "child_frame_id of poses and tf"});
    p.Declare({"camera_frame", std::string("camera"), "frame_id of observations"});
    p.Declare({"publish_ros", true, "also publish rt/<ns>/pose and rt/<ns>/tf (ROS 2 types)"});
    p.Declare(
        {"dot_sigma_px", 0.031, "dot centroid noise per axis, scales the covariance", 0.001, 10.0});
    p.Declare({"predicted_search", true,
               "also look for the map's landmarks that the pose puts in view and detection "
               "missed, at their predicted cells, and fit the pose again with them"});
    p.Declare({"debug_image_rate_hz", 0.0,
               "publish the detection overlay (blobs, landmarks, rejected candidates with "
               "reasons) on rt/<ns>/zenith/debug_image (sensor_msgs/Image) and "
               "zenith/debug_image/compressed (JPEG) at most this often, drawn only while "
               "one of them has a reader; 0: off",
               0.0, 30.0});
  }

  std::string Fault() const override { return worker_.error(); }
  runtime::StatusReport Status() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    runtime::StatusReport s(map_version_ > 0 || map_landmarks_ > 0
                                ? "localizing on map version " + std::to_string(map_version_) +
                                      " of " + (map_id_.empty() ? "the file" : "'" + map_id_ + "'")
                                : "waiting for a map");
    if (state() == runtime::State::kActive && map_landmarks_ == 0)
      s.Raise(runtime::StatusReport::Level::kWarn, "no map: no poses");
    s.Set("frames", frames_.load())
        .Set("debug_images", debug_images_.load())
        .Set("poses", poses_)
        .Set("predicted_landmarks", predicted_landmarks_.load())
        .Set("map_version", map_version_)
        .Set("map_landmarks", map_landmarks_)
        .Set("map_id", map_id_)
        .Set("maps_taken", maps_taken_)
        .Set("maps_republished", maps_same_)
        .Set("maps_refused", maps_refused_)
        .Set("maps_held_back", maps_held_)
        .Set("latency_p50_ms", latency_ms_.Quantile(0.5))
        .Set("latency_p99_ms", latency_ms_.Quantile(0.99))
        .Set("frames_dropped_busy", frames_in_dropped_)
        .Set("bad_samples", bad_samples_)
        .Set("calibrations_taken", calibrations_taken_);
    if (truth_poses_ > 0) {
      s.Set("truth_poses", truth_poses_)
          .Set("error_vs_truth_p50_mm", error_mm_.Quantile(0.5))
          .Set("error_vs_truth_max_mm", max_error_mm_);
    }
    s.SetIfAny("last_map_refusal", last_map_refusal_).SetIfAny("last_error", last_error_);
    return s;
  }

 protected:
  bool ValidateParameters(std::string* why) const override {
    if (parameters().Get<std::string>("calibration").empty()) {
      *why = "parameter 'calibration': the camera's camera_info YAML is required";
      return false;
    }
    return true;
  }

  runtime::Result OnConfigure(std::string* why) override {
    const auto& p = parameters();
    const std::string& ns = context().ros_namespace;
    auto& dp = participant();
    poses_out_.emplace(dp, dds::RosTopicName(ns, messages::topics::kPose), dds::QosProfile::kState);
    ros_poses_out_.emplace(dp, dds::RosTopicName(ns, messages::topics::kRosPose),
                           dds::QosProfile::kState);
    tf_out_.emplace(dp, dds::RosTopicName(ns, messages::topics::kTf), dds::QosProfile::kState);
    tf_static_out_.emplace(dp, dds::RosTopicName(ns, messages::topics::kTfStatic),
                           dds::QosProfile::kLatched);
    observations_out_.emplace(dp, dds::RosTopicName(ns, messages::topics::kObservations),
                              dds::QosProfile::kState);
    maps_in_.emplace(dp, dds::RosTopicName("", messages::topics::kMap), dds::QosProfile::kMap);
    calibrations_in_.emplace(dp, dds::RosTopicName(ns, messages::topics::kCalibrationResult),
                             dds::QosProfile::kCommand);
    if (p.Get<double>("debug_image_rate_hz") > 0.0) {
      debug_images_out_.emplace(dp, dds::RosTopicName(ns, messages::topics::kDebugImage),
                                dds::QosProfile::kImage);
      debug_jpegs_out_.emplace(dp, dds::RosTopicName(ns, messages::topics::kDebugImageCompressed),
                               dds::QosProfile::kImage);
    }
    if (const auto results = p.Get<std::string>("results_channel"); !results.empty())
      results_out_ = context().channels->Get<LocalizationOutput>(results);
    try {
      frames_in_.emplace(*this, p.Get<std::string>("frames"), p.Get<std::string>("channel"), 2);
    } catch (const InputError& e) {
      *why = e.what();
      return runtime::Result::kFailure;
    }
    return runtime::Result::kSuccess;
  }

  runtime::Result OnActivate(std::string* why) override {
    const auto& p = parameters();
    try {
      camera_ = LoadCameraInfo(p.Get<std::string>("calibration"));
      robot_ = LoadRobotConfigOrDefault(p.Get<std::string>("robot"));
      const auto map = p.Get<std::string>("map");
      if (!map.empty()) UseMap(std::make_shared<const LandmarkMap>(LoadLandmarkMap(map)), "", 0);
    } catch (const InputError& e) {
      *why = e.what();
      return runtime::Result::kFailure;
    }
    // The camera mount, for ROS 2 tools and the mapper: base -> camera on tf_static.
    messages::TfMessage mount(robot_.T_base_camera, messages::NowNs(),
                              p.Get<std::string>("base_frame"), p.Get<std::string>("camera_frame"));
    tf_static_out_->Write(mount.get());
    frames_.store(0);
    debug_images_.store(0);
    worker_.Start([this](const auto& stop) { Run(stop); });
    return runtime::Result::kSuccess;
  }

  runtime::Result OnDeactivate(std::string*) override {
    worker_.Stop();
    return runtime::Result::kSuccess;
  }

  runtime::Result OnCleanup(std::string*) override {
    frames_in_.reset();
    results_out_.reset();
    poses_out_.reset();
    ros_poses_out_.reset();
    tf_out_.reset();
    tf_static_out_.reset();
    observations_out_.reset();
    debug_images_out_.reset();
    debug_jpegs_out_.reset();
    maps_in_.reset();
    calibrations_in_.reset();
    return runtime::Result::kSuccess;
  }

  runtime::Result OnShutdown(std::string* why) override {
    OnDeactivate(why);
    return OnCleanup(why);
  }

 private:
  // Rebuilds the detector and localizer for a map and the current camera.
  void UseMap(std::shared_ptr<const LandmarkMap> map, const std::string& map_id,
              std::uint32_t version) {
    detect::Detector detector;
    detector.SetCamera(camera_);
    localize::LocalizerOptions options;
    options.dot_sigma_px = parameters().Get<double>("dot_sigma_px");
    std::unique_ptr<localize::Localizer> localizer;
    if (map) localizer = std::make_unique<localize::Localizer>(*map, camera_, robot_, options);
    detector.SetMap(map ? std::optional<LandmarkMap>(*map) : std::nullopt);
    map_ = std::move(map);
    detector_ = std::move(detector);
    localizer_ = std::move(localizer);
    std::lock_guard<std::mutex> lock(mutex_);
    map_id_ = map_id;
    map_version_ = version;
    map_landmarks_ = map_ ? static_cast<int>(map_->landmarks.size()) : 0;
  }

  // An input refused (a sample, a map, a calibration, a frame): counted and kept for the
  // status; the component carries on.
  void Refused(const std::string& what) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++bad_samples_;
    last_error_ = what;
  }

  // Map and calibration updates: taken between frames.
  void TakeUpdates() {
    if (parameters().Get<bool>("follow_map_topic") || !map_) {
      // Each offered map in turn, by the rules of zenith/map/map_update.hpp.
      maps_in_->TakeEach(
          [&](const zenith_msgs_msg_dds__LandmarkMap_& m, const dds_sample_info_t& info) {
            try {
              LandmarkMap offered = messages::ParseMap(m);
              // map_id_ and map_version_ are written by this thread only (UseMap).
              const map::MapOffer offer{&offered, m.map_id ? m.map_id : "", m.version, m.replace};
              const map::MapDecision decision =
                  map::DecideMapUpdate({map_.get(), map_id_, map_version_}, offer);
              if (decision.verdict == map::MapVerdict::kTake) {
                UseMap(std::make_shared<const LandmarkMap>(std::move(offered)), offer.map_id,
                       offer.version);
                std::lock_guard<std::mutex> lock(mutex_);
                ++maps_taken_;
                return;
              }
              const std::string writer = maps_in_->reader().WriterOf(info);
              std::lock_guard<std::mutex> lock(mutex_);
              if (decision.verdict == map::MapVerdict::kSame) {
                ++maps_same_;
                return;
              }
              ++(decision.verdict == map::MapVerdict::kHold ? maps_held_ : maps_refused_);
              last_map_refusal_ = decision.reason + " (from " + writer + ")";
            } catch (const InputError& e) {
              Refused(std::string("map rejected: ") + e.what());
            }
          });
    }
    // A new calibration, from the result's content: the file it names may be on another
    // host.
    std::optional<CameraModel> calibrated;
    calibrations_in_->TakeEach(
        [&](const zenith_msgs_msg_dds__CalibrationResult_& r, const dds_sample_info_t&) {
          if (!r.ok) return;  // a failed session: nothing to take
          try {
            const CameraModel camera = messages::ParseCalibrationResultCamera(r);
            if (camera.width_px != camera_.width_px || camera.height_px != camera_.height_px)
              throw InputError("calibration result " + std::to_string(r.request_id) + ": for " +
                               std::to_string(camera.width_px) + "x" +
                               std::to_string(camera.height_px) + " images, the camera's are " +
                               std::to_string(camera_.width_px) + "x" +
                               std::to_string(camera_.height_px));
            calibrated = camera;
          } catch (const InputError& e) {
            Refused(std::string("calibration rejected: ") + e.what());
          }
        });
    if (calibrated) {
      camera_ = *calibrated;
      UseMap(map_, map_id_, map_version_);
      std::lock_guard<std::mutex> lock(mutex_);
      ++calibrations_taken_;
    }
  }

  void Run(const std::atomic<bool>& stop) {
    while (!stop) {
      TakeUpdates();
      const auto frame = frames_in_->Next(std::chrono::milliseconds(50),
                                          [this](const std::string& e) { Refused(e); });
      {
        std::lock_guard<std::mutex> lock(mutex_);
        frames_in_dropped_ = frames_in_->dropped();
      }
      if (frame) Process(*frame);
    }
  }

  void Process(const camera::Frame& frame) {
    ++frames_;
    const auto& p = parameters();
    const std::int64_t stamp = frame.host_time_ns;
    localize::FrameLocalization read;
    try {
      if (localizer_) {
        localize::PredictedSearchOptions search;
        search.enabled = p.Get<bool>("predicted_search");
        read = localize::LocalizeFrame(frame.image, detector_, *localizer_, stamp, search);
      } else {
        read.detection = detector_.Detect(frame.image);
      }
    } catch (const InputError& e) {
      Refused(std::string("frame ") + std::to_string(frame.sequence) + ": " + e.what());
      return;
    }
    const detect::DetectionResult& detections = read.detection;
    predicted_landmarks_ += static_cast<std::uint64_t>(read.predicted_landmarks);
    PublishDebugImage(frame, detections);
    // What detection saw: the predicted search's finds are measured where the pose put
    // them, and go to the pose only (weighed by their spread), not to map building.
    std::vector<detect::Detection> seen(detections.landmarks.begin(),
                                        detections.landmarks.end() - read.predicted_landmarks);
    seen.insert(seen.end(), detections.unknown.begin(), detections.unknown.end());
    if (!seen.empty()) {
      messages::ObservationsMessage observations(seen, stamp, frame.sequence,
                                                 p.Get<std::string>("camera_frame"));
      observations_out_->Write(observations.get());
    }
    const std::optional<localize::RobotPose>& pose = read.pose;
    if (results_out_)
      results_out_->Publish(
          std::make_shared<const LocalizationOutput>(LocalizationOutput{stamp, pose, map_}));
    if (!pose) return;
    const messages::PoseFrames frames{p.Get<std::string>("map_frame"),
                                      p.Get<std::string>("base_frame")};
    std::uint32_t version;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      version = map_version_;
    }
    messages::PoseMessage message(*pose, frames, version);
    poses_out_->Write(message.get());
    if (p.Get<bool>("publish_ros")) {
      messages::RosPoseMessage ros(*pose, frames);
      ros_poses_out_->Write(ros.get());
      messages::TfMessage tf(*pose, frames);
      tf_out_->Write(tf.get());
    }
    const double latency_ms = static_cast<double>(messages::NowNs() - frame.host_time_ns) * 1e-6;
    std::lock_guard<std::mutex> lock(mutex_);
    ++poses_;
    latency_ms_.Add(latency_ms);
    if (frame.T_world_base_truth) {  // a simulated camera: how far off the truth, in the plane
      const double error_mm =
          1e3 * (pose->T_world_base.translation() - frame.T_world_base_truth->translation())
                    .head<2>()
                    .norm();
      error_mm_.Add(error_mm);
      max_error_mm_ = std::max(max_error_mm_, error_mm);
      ++truth_poses_;
    }
  }

  // The overlay, at most debug_image_rate_hz and only for readers (drawing costs
  // milliseconds: not every frame). Raw for ROS 2 tools on the robot; JPEG, about ten times
  // smaller, for monitors across a network: a best-effort sample of megabytes is lost
  // whole when one of its thousands of fragments is.
  void PublishDebugImage(const camera::Frame& frame, const detect::DetectionResult& detections) {
    if (!debug_images_out_) return;
    const auto now = std::chrono::steady_clock::now();
    const auto period =
        std::chrono::duration<double>(1.0 / parameters().Get<double>("debug_image_rate_hz"));
    if (now - last_debug_image_ < period) return;
    // The readers are asked at the overlay's rate, not every frame.
    last_debug_image_ = now;
    const bool raw = debug_images_out_->Matched() > 0, jpeg = debug_jpegs_out_->Matched() > 0;
    if (!raw && !jpeg) return;
    const cv::Mat overlay = detect::DrawDebugOverlay(frame.image, detections);
    ++debug_images_;
    const std::string camera_frame = parameters().Get<std::string>("camera_frame");
    if (raw)
      debug_images_out_->Write(
          messages::RosImageMessage(overlay, frame.host_time_ns, camera_frame).get());
    if (jpeg)
      debug_jpegs_out_->Write(messages::RosCompressedImageMessage(overlay, kOverlayJpegQuality,
                                                                  frame.host_time_ns, camera_frame)
                                  .get());
  }

  // Set up in configure.
  std::optional<FrameInput> frames_in_;
  std::shared_ptr<runtime::Channel<LocalizationOutput>> results_out_;  // results_channel
  std::optional<dds::Publisher<zenith_msgs_msg_dds__Pose_>> poses_out_;
  std::optional<dds::Publisher<geometry_msgs_msg_dds__PoseWithCovarianceStamped_>> ros_poses_out_;
  std::optional<dds::Publisher<tf2_msgs_msg_dds__TFMessage_>> tf_out_;
  std::optional<dds::Publisher<tf2_msgs_msg_dds__TFMessage_>> tf_static_out_;  // the mount
  std::optional<dds::Publisher<zenith_msgs_msg_dds__LandmarkObservations_>> observations_out_;
  std::optional<dds::Subscriber<zenith_msgs_msg_dds__LandmarkMap_>> maps_in_;
  std::optional<dds::Subscriber<zenith_msgs_msg_dds__CalibrationResult_>> calibrations_in_;
  // On request (debug_image_rate_hz > 0).
  static constexpr int kOverlayJpegQuality = 85;
  std::optional<dds::Publisher<sensor_msgs_msg_dds__Image_>> debug_images_out_;
  std::optional<dds::Publisher<sensor_msgs_msg_dds__CompressedImage_>> debug_jpegs_out_;
  std::chrono::steady_clock::time_point last_debug_image_{};
  // Owned by the worker thread while active.
  CameraModel camera_;
  RobotConfig robot_;
  std::shared_ptr<const LandmarkMap> map_;  // shared with results_channel's readers
  detect::Detector detector_;
  std::unique_ptr<localize::Localizer> localizer_;
  // Shared with Status().
  mutable std::mutex mutex_;
  std::atomic<std::uint64_t> frames_{0};
  std::atomic<std::uint64_t> debug_images_{0};         // overlays drawn
  std::atomic<std::uint64_t> predicted_landmarks_{0};  // found by the predicted search
  std::uint64_t poses_ = 0, bad_samples_ = 0, frames_in_dropped_ = 0, calibrations_taken_ = 0;
  // Written by the worker (UseMap) under mutex_; the worker reads them without it.
  std::string map_id_;  // empty: the map from the file
  std::uint32_t map_version_ = 0;
  int map_landmarks_ = 0;
  std::uint64_t maps_taken_ = 0, maps_same_ = 0, maps_refused_ = 0, maps_held_ = 0;
  std::string last_map_refusal_;
  RecentValues latency_ms_;
  RecentValues error_mm_;  // planar error vs the simulator's truth, where frames carry it
  double max_error_mm_ = 0.0;
  std::uint64_t truth_poses_ = 0;
  std::string last_error_;
  // Last, so that it is destroyed first: a component destroyed while active joins its
  // thread before the members the thread uses go.
  runtime::Worker worker_;
};

}  // namespace zenith::components

ZENITH_REGISTER_COMPONENT(zenith::components::LocalizerComponent, "zenith::LocalizerComponent")

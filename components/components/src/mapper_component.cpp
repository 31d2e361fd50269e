// MapperComponent: serves the fleet's landmark map and, while active (mapping mode),
// builds it from the observations the localizers publish.
//
// configure: loads the map file (if there is one) and publishes it on rt/zenith/landmark_map
//            (reliable, transient-local: late joiners get it). The version is kept beside
//            the map (MAP.version, with the file's hash), so a restart serves the same map
//            under the same version, and a file changed meanwhile under the next one.
// inactive:  serving. With watch_map_file, a map file replaced by an operator (checked every
//            second) is loaded and published with a new version; a file that does not
//            load is reported and the last good map stays served.
// activate:  mapping mode. Frames with landmarks are collected from each robot, each with
//            that robot's own camera: its camera model from rt/<ns>/camera/camera_info and
//            its mount from rt/<ns>/tf_static (both transient-local), the `calibration` and
//            `robot` files only for a robot that publishes none. Only keyframes are kept
//            (core/map/keyframes: a robot at 30 Hz repeats itself), at most `max_frames`.
//            Every `rebuild_every` new keyframes the map is rebuilt on a thread of its own,
//            while intake goes on and the current version stays served: a local update
//            (the new keyframes only, over the map served, which holds what they do not
//            see) while they are few against all kept, else a global solve over every
//            keyframe (chaining + global optimisation, core/map), at least every
//            `global_every` rebuilds. The new version is written atomically (the previous
//            file kept as .bak) and published.
// deactivate: a last rebuild if frames are pending, then serving only.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <mutex>
#include <sstream>
#include <thread>

#include "zenith/io/error.hpp"
#include "zenith/io/files.hpp"
#include "zenith/map/keyframes.hpp"
#include "zenith/map/observation_gate.hpp"
#include "zenith/messages/messages.hpp"
#include "zenith/messages/topics.hpp"
#include "zenith/runtime/component.hpp"
#include "zenith/runtime/worker.hpp"

namespace zenith::components {

class MapperComponent final : public runtime::Component {
 public:
  explicit MapperComponent(std::string name) : Component(std::move(name)) {
    auto& p = parameters();
    p.Declare(
        {"map_file", std::string(""), "the map file: loaded at start, written on every rebuild"});
    p.Declare({"calibration", std::string(""),
               "camera_info YAML for robots that publish no camera/camera_info (mapping)"});
    p.Declare({"robot", std::string(""),
               "robot file with the camera mount for robots that publish no tf_static"});
    p.Declare({"base_frame", std::string("base_link"), "parent frame of the mount on tf_static"});
    p.Declare({"camera_frame", std::string("camera"), "child frame of the mount on tf_static"});
    p.Declare({"namespaces", std::string(""),
               "robots whose observations to map, space-separated (empty: this container's)"});
    p.Declare({"reference_id", std::int64_t{0},
               "landmark that fixes the world frame of a new map (0: the first seen)", 0.0,
               4095.0});
    p.Declare(
        {"rebuild_every", std::int64_t{30}, "rebuild after this many new keyframes", 1.0, 1e6});
    p.Declare({"max_frames", std::int64_t{50000},
               "keyframes kept for mapping (oldest dropped, counted)", 10.0, 1e7});
    p.Declare({"global_every", std::int64_t{10},
               "a global solve over every keyframe at least every this many rebuilds; the "
               "others are local updates (1: always global)",
               1.0, 1e6});
    p.Declare({"keyframe_motion_pitches", 2.0,
               "a frame is kept when its landmarks moved this many cell pitches in the image "
               "since the robot's last kept frame, or it sees others (0: every frame)",
               0.0, 1000.0});
    p.Declare({"optimize", true, "global optimisation after chaining"});
    p.Declare({"level_floor", true,
               "robots drive on a level floor: each frame held near level and floor height "
               "(false for ramps, several floor levels)"});
    p.Declare({"min_observations", std::int64_t{3},
               "frames a new landmark needs to enter the map (misread IDs are seen rarely)", 1.0,
               1e6});
    p.Declare({"gate_min_observations", std::int64_t{10},
               "observations that disagree with a mapped landmark seen in at least this many "
               "frames are gated, not mapped (0: no gate)",
               0.0, 1e6});
    p.Declare({"map_id", std::string(""),
               "the map's identity on the topic, which localizers follow (empty: the map file's "
               "name without folder and extension)"});
    p.Declare({"replace_maps", false,
               "publish with the replace flag: localizers take the map even when it removes "
               "most landmarks, moves the reference or is another map_id"});
    p.Declare({"watch_map_file", true,
               "while serving, publish a replaced map file with a new version (checked every "
               "second)"});
  }

  std::string Fault() const override {
    for (const runtime::Worker* w : {&worker_, &rebuilder_, &watcher_})
      if (!w->error().empty()) return w->error();
    return "";
  }
  runtime::StatusReport Status() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    runtime::StatusReport s(
        std::string(state() == runtime::State::kActive ? "mapping" : "serving") + " map version " +
        std::to_string(version_));
    s.Set("map_version", version_)
        .Set("map_landmarks", landmarks_)
        .Set("frames_received", frames_received_)
        .Set("frames_redundant", frames_redundant_)
        .Set("frames_kept", frames_.size())
        .Set("frames_dropped", frames_dropped_)
        .Set("frames_pending", pending_.load())
        .Set("rebuilding", rebuilding_.load())
        .Set("rebuilds", rebuilds_)
        .Set("local_updates", local_updates_)
        .Set("last_rebuild_s", last_rebuild_s_)
        .Set("last_local_update_s", last_local_update_s_)
        .Set("bad_samples", bad_samples_);
    int own_camera = 0, own_mount = 0;
    std::uint64_t lost = 0;  // observations their robots gave up on before they were taken
    for (const auto& r : robots_) {
      own_camera += r->camera.has_value(), own_mount += r->mount.has_value();
      lost += r->observations->Lost();
    }
    s.Set("observations_lost", lost);
    s.Set("robots", robots_.size())
        .Set("robots_with_camera_info", own_camera)
        .Set("robots_with_tf_static", own_mount)
        .Set("observations_gated", gated_)
        .SetIfAny("last_gated", last_gated_)
        .Set("frames_without_camera", frames_without_camera_)
        .SetIfAny("last_build", last_report_)
        .SetIfAny("last_error", last_error_);
    return s;
  }

 protected:
  bool ValidateParameters(std::string* why) const override {
    if (parameters().Get<std::string>("map_file").empty()) {
      *why = "parameter 'map_file': the mapper needs a file to keep the map in";
      return false;
    }
    return true;
  }

  runtime::Result OnConfigure(std::string* why) override {
    const auto path = parameters().Get<std::string>("map_file");
    if (path.empty()) {
      *why = "parameter 'map_file': the mapper needs a file to keep the map in";
      return runtime::Result::kFailure;
    }
    LandmarkMap map;
    std::string contents;
    std::error_code error;
    try {
      if (std::filesystem::exists(path, error)) {
        contents = ReadFile(path);
        map = ParseLandmarkMap(contents, path);
      }
    } catch (const InputError& e) {
      *why = e.what();  // a corrupt map file is never overwritten
      return runtime::Result::kFailure;
    }
    const StoredVersion stored = ReadStoredVersion(path);
    const std::uint64_t hash = ContentHash(contents);
    maps_out_.emplace(participant(), dds::RosTopicName("", messages::topics::kMap),
                      dds::QosProfile::kMap);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      frames_.clear();
      rigs_.clear();
      // The same file as when the version was stored: the same version.
      version_ = stored.version - (stored.version > 0 && stored.hash == hash ? 1 : 0);
      initial_map_ = map;
    }
    Publish(map, hash);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      watched_ = FileStamp(path);
    }
    if (parameters().Get<bool>("watch_map_file"))
      watcher_.Start([this](const auto& stop) { WatchMapFile(stop); });
    return runtime::Result::kSuccess;
  }

  runtime::Result OnActivate(std::string* why) override {
    const auto& p = parameters();
    try {
      const auto calibration = p.Get<std::string>("calibration");
      fallback_camera_.reset();
      if (!calibration.empty()) fallback_camera_ = LoadCameraInfo(calibration);
      fallback_robot_ = LoadRobotConfigOrDefault(p.Get<std::string>("robot"));
    } catch (const InputError& e) {
      *why = e.what();
      return runtime::Result::kFailure;
    }
    std::istringstream names(p.Get<std::string>("namespaces"));
    std::vector<std::string> namespaces;
    for (std::string ns; names >> ns;) namespaces.push_back(ns);
    if (namespaces.empty()) namespaces.push_back(context().ros_namespace);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      robots_.clear();  // frames kept from before keep their rigs
      for (const auto& ns : namespaces) {
        auto r = std::make_unique<Robot>();
        r->ros_namespace = ns;
        r->observations = std::make_unique<ObservationSubscriber>(
            participant(), dds::RosTopicName(ns, messages::topics::kObservations),
            dds::QosProfile::kIntake);
        r->camera_info = std::make_unique<CameraInfoSubscriber>(
            participant(), dds::RosTopicName(ns, messages::topics::kCameraInfo),
            dds::QosProfile::kLatched);
        r->tf_static = std::make_unique<TfSubscriber>(
            participant(), dds::RosTopicName(ns, messages::topics::kTfStatic),
            dds::QosProfile::kLatched);
        robots_.push_back(std::move(r));
      }
    }
    const double motion = p.Get<double>("keyframe_motion_pitches");
    if (motion > 0) {
      map::KeyframeOptions keyframe_options;
      keyframe_options.min_motion_pitches = motion;
      keyframes_.emplace(keyframe_options);
    } else {
      keyframes_.reset();
    }
    rebuilder_.Start([this](const auto& stop) { RebuildWhenAsked(stop); });
    worker_.Start([this](const auto& stop) { Run(stop); });
    return runtime::Result::kSuccess;
  }

  runtime::Result OnDeactivate(std::string*) override {
    worker_.Stop();
    rebuilder_.Stop();  // a rebuild under way ends first
    if (pending_ > 0) Rebuild();
    std::lock_guard<std::mutex> lock(mutex_);
    robots_.clear();
    return runtime::Result::kSuccess;
  }

  runtime::Result OnCleanup(std::string*) override {
    watcher_.Stop();
    maps_out_.reset();
    return runtime::Result::kSuccess;
  }

  runtime::Result OnShutdown(std::string* why) override {
    if (state() == runtime::State::kActive) OnDeactivate(why);
    return OnCleanup(why);
  }

 private:
  using ObservationSubscriber = dds::Subscriber<zenith_msgs_msg_dds__LandmarkObservations_>;
  using CameraInfoSubscriber = dds::Subscriber<sensor_msgs_msg_dds__CameraInfo_>;
  using TfSubscriber = dds::Subscriber<tf2_msgs_msg_dds__TFMessage_>;

  // A robot being mapped: its observations, and its camera model and mount as it publishes
  // them. `rig` indexes rigs_: the rig its frames are mapped with, a new one whenever its
  // camera or mount changes (frames taken before keep theirs).
  struct Robot {
    std::string ros_namespace;
    std::unique_ptr<ObservationSubscriber> observations;
    std::unique_ptr<CameraInfoSubscriber> camera_info;
    std::unique_ptr<TfSubscriber> tf_static;
    std::optional<CameraModel> camera;       // from camera_info
    std::optional<Eigen::Isometry3d> mount;  // T_base_camera from tf_static
    std::optional<std::size_t> rig;
    // Since when its camera_info or tf_static is awaited: the files stand in for them
    // only after kOwnRigWait.
    std::optional<std::chrono::steady_clock::time_point> awaiting_own_since;
  };
  // How long a robot's camera_info and tf_static (transient-local) may take to be
  // discovered and delivered before its frames are mapped with the files' camera and
  // mount; its frames meanwhile are dropped and counted.
  static constexpr std::chrono::seconds kOwnRigWait{3};

  // The version published last and the hash of the map file it was published from.
  struct StoredVersion {
    std::uint32_t version = 0;
    std::uint64_t hash = 0;
  };
  static std::string VersionFile(const std::string& map_file) { return map_file + ".version"; }
  std::string MapId() const {
    const std::string id = parameters().Get<std::string>("map_id");
    return id.empty()
               ? std::filesystem::path(parameters().Get<std::string>("map_file")).stem().string()
               : id;
  }
  static StoredVersion ReadStoredVersion(const std::string& map_file) {
    StoredVersion stored;
    std::error_code error;
    if (!std::filesystem::exists(VersionFile(map_file), error)) return stored;
    std::istringstream in(ReadFile(VersionFile(map_file)));
    std::string key_version, key_hash;
    if (!(in >> key_version >> stored.version >> key_hash >> std::hex >> stored.hash) ||
        key_version != "version" || key_hash != "map_file_fnv1a64") {
      return {};  // unreadable: start over at version 1, as for a new map
    }
    return stored;
  }
  // FNV-1a, 64 bits: tells whether the map file is the one a version was published from.
  static std::uint64_t ContentHash(const std::string& bytes) {
    std::uint64_t h = 14695981039346656037ull;
    for (const unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
    return h;
  }
  // Modification time and size: what the watcher compares between checks.
  static std::pair<std::int64_t, std::uintmax_t> FileStamp(const std::string& path) {
    std::error_code error;
    const auto time = std::filesystem::last_write_time(path, error);
    if (error) return {0, 0};
    const auto size = std::filesystem::file_size(path, error);
    return {static_cast<std::int64_t>(time.time_since_epoch().count()), error ? 0 : size};
  }

  // Publishes `map` with the next version and stores that version beside the map file,
  // with the hash of the file's contents.
  void Publish(const LandmarkMap& map, std::uint64_t file_hash) {
    std::uint32_t version;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      version = ++version_;
      landmarks_ = static_cast<int>(map.landmarks.size());
      published_hash_ = file_hash;
      gate_map_ = map;
      gate_.reset();
    }
    if (map.landmarks.empty()) return;  // nothing to serve yet
    const std::string path = parameters().Get<std::string>("map_file");
    std::ostringstream stored;
    stored << "version " << version << "\nmap_file_fnv1a64 " << std::hex << file_hash << "\n";
    try {
      WriteFileAtomic(VersionFile(path), stored.str());
    } catch (const InputError& e) {
      std::lock_guard<std::mutex> lock(mutex_);
      last_error_ = e.what();
    }
    messages::MapMessage message(map, MapId(), version, messages::NowNs(),
                                 parameters().Get<bool>("replace_maps"));
    maps_out_->Write(message.get());
  }

  // Serving: a map file replaced by an operator is published with a new version.
  void WatchMapFile(const std::atomic<bool>& stop) {
    const std::string path = parameters().Get<std::string>("map_file");
    while (!stop) {
      for (int i = 0; i < 20 && !stop; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      if (stop || state() == runtime::State::kActive) continue;  // mapping owns the file
      const auto stamp = FileStamp(path);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (stamp == watched_ || stamp.second == 0) continue;
        watched_ = stamp;
      }
      try {
        const std::string contents = ReadFile(path);
        const std::uint64_t hash = ContentHash(contents);
        {
          std::lock_guard<std::mutex> lock(mutex_);
          if (hash == published_hash_) continue;  // touched, not changed
        }
        const LandmarkMap map = ParseLandmarkMap(contents, path);
        {
          std::lock_guard<std::mutex> lock(mutex_);
          initial_map_ = map;
        }
        Publish(map, hash);
      } catch (const InputError& e) {
        std::lock_guard<std::mutex> lock(mutex_);
        ++bad_samples_;
        last_error_ =
            std::string(e.what()) + " (still serving version " + std::to_string(version_) + ")";
      }
    }
  }

  // Intake: every robot's observations, waited for together; keyframes kept.
  void Run(const std::atomic<bool>& stop) {
    const auto rebuild_every = parameters().Get<std::int64_t>("rebuild_every");
    const auto max_frames = static_cast<std::size_t>(parameters().Get<std::int64_t>("max_frames"));
    const auto gate_min_observations = parameters().Get<std::int64_t>("gate_min_observations");
    dds::WaitSet waitset(participant());
    for (auto& robot : robots_) waitset.Attach(robot->observations->reader());
    while (!stop) {
      waitset.Wait(std::chrono::milliseconds(50));
      for (auto& robot : robots_) {
        UpdateRig(*robot);
        robot->observations->TakeEach(
            [&](const zenith_msgs_msg_dds__LandmarkObservations_& m, const dds_sample_info_t&) {
              try {
                map::FrameObservation frame = messages::ParseObservations(m);
                if (frame.landmarks.empty()) return;
                std::lock_guard<std::mutex> lock(mutex_);
                ++frames_received_;
                if (!robot->rig) {
                  ++frames_without_camera_;
                  return;
                }
                if (keyframes_ && !keyframes_->Accept(robot->ros_namespace, frame)) {
                  ++frames_redundant_;
                  return;
                }
                frame.rig = *robot->rig;
                frame.source = robot->ros_namespace + " " + frame.source;
                if (gate_min_observations > 0) {
                  map::GatedFrame gated = Gate(frame, static_cast<int>(gate_min_observations));
                  for (int id : gated.gated)
                    ++gated_,
                        last_gated_ = "landmark " + std::to_string(id) + " in " + frame.source;
                  frame = std::move(gated.frame);
                  if (frame.landmarks.empty()) return;
                }
                frames_.push_back(std::move(frame));
                if (frames_.size() > max_frames) {
                  frames_.pop_front();
                  ++frames_dropped_;
                }
                ++pending_;
              } catch (const InputError& e) {
                std::lock_guard<std::mutex> lock(mutex_);
                ++bad_samples_;
                last_error_ = e.what();
              }
            },
            64);
      }
      if (pending_ >= rebuild_every) {
        std::lock_guard<std::mutex> lock(mutex_);
        rebuild_asked_ = true;
        rebuild_wake_.notify_one();
      }
    }
  }

  // The background solve: one rebuild at a time, each over the keyframes of its start;
  // intake goes on meanwhile, and the map served stays the last one built.
  void RebuildWhenAsked(const std::atomic<bool>& stop) {
    while (!stop) {
      {
        std::unique_lock<std::mutex> lock(mutex_);
        rebuild_wake_.wait_for(lock, std::chrono::milliseconds(100),
                               [&] { return rebuild_asked_ || stop; });
        if (!rebuild_asked_) continue;
        rebuild_asked_ = false;
      }
      Rebuild();
    }
  }

  // The robot's newest camera_info and tf_static, and the rig its next frames are mapped
  // with: its own camera and mount where it publishes them, else the files'.
  void UpdateRig(Robot& robot) {
    const std::string ns = robot.ros_namespace.empty() ? "/" : robot.ros_namespace;
    std::optional<CameraModel> camera;
    std::optional<Eigen::Isometry3d> mount;
    std::vector<std::string> errors;
    robot.camera_info->TakeEach(
        [&](const sensor_msgs_msg_dds__CameraInfo_& m, const dds_sample_info_t&) {
          try {
            camera = messages::ParseCameraInfo(m, ns + " camera_info");
          } catch (const InputError& e) {
            errors.push_back(e.what());
          }
        });
    robot.tf_static->TakeEach([&](const tf2_msgs_msg_dds__TFMessage_& m, const dds_sample_info_t&) {
      try {
        if (auto T = messages::ParseTransform(m, parameters().Get<std::string>("base_frame"),
                                              parameters().Get<std::string>("camera_frame"),
                                              ns + " tf_static"))
          mount = T;
      } catch (const InputError& e) {
        errors.push_back(e.what());
      }
    });
    std::lock_guard<std::mutex> lock(mutex_);
    bad_samples_ += errors.size();
    if (!errors.empty()) last_error_ = errors.back();
    bool changed = !robot.rig;
    if (camera && (!robot.camera || !SameProjection(*robot.camera, *camera))) {
      robot.camera = std::move(camera);
      changed = true;
    }
    if (mount && (!robot.mount || !mount->isApprox(*robot.mount, 1e-12))) {
      robot.mount = mount;
      changed = true;
    }
    if (!changed) return;
    // A robot's own camera and mount are waited for, so that its first frames are not
    // mapped with the files' camera or mount while discovery has not yet matched (or
    // delivered) its camera_info and tf_static.
    if (!robot.rig && (!robot.camera || !robot.mount)) {
      const auto now = std::chrono::steady_clock::now();
      if (!robot.awaiting_own_since) robot.awaiting_own_since = now;
      if (now - *robot.awaiting_own_since < kOwnRigWait) return;  // its frames: dropped, counted
    }
    const std::optional<CameraModel>& model = robot.camera ? robot.camera : fallback_camera_;
    if (!model) return;  // no camera model yet: its frames are dropped, counted
    map::CameraRig rig{*model, fallback_robot_};
    if (robot.mount) rig.robot.T_base_camera = *robot.mount;
    rigs_.push_back(std::move(rig));
    robot.rig = rigs_.size() - 1;
  }

  // A new version: a local update (the keyframes since the last version, over the map
  // served) while they are under a fifth of all kept and fewer than `global_every`
  // rebuilds have passed since the last global solve; else a global solve.
  void Rebuild() {
    std::vector<map::FrameObservation> frames;
    std::vector<map::CameraRig> rigs;
    LandmarkMap served;
    bool local = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      const auto recent = static_cast<std::size_t>(
          std::min<std::int64_t>(pending_, static_cast<std::int64_t>(frames_.size())));
      local = !gate_map_.landmarks.empty() && 5 * recent < frames_.size() &&
              since_global_ + 1 < parameters().Get<std::int64_t>("global_every");
      frames.assign(local ? frames_.end() - static_cast<std::ptrdiff_t>(recent) : frames_.begin(),
                    frames_.end());
      if (local) served = gate_map_;
      rigs = rigs_;
      pending_ = 0;
    }
    rebuilding_ = true;
    const auto start = std::chrono::steady_clock::now();
    struct Done {
      MapperComponent* self;
      std::chrono::steady_clock::time_point start;
      bool local;
      ~Done() {
        std::lock_guard<std::mutex> lock(self->mutex_);
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        (local ? self->last_local_update_s_ : self->last_rebuild_s_) = s;
        self->rebuilding_ = false;
      }
    } done{this, start, local};
    const auto& p = parameters();
    map::MapBuildOptions options;
    options.reference_id = static_cast<int>(p.Get<std::int64_t>("reference_id"));
    options.optimize = p.Get<bool>("optimize");
    options.level_floor = p.Get<bool>("level_floor");
    options.vetting.min_observations = static_cast<int>(p.Get<std::int64_t>("min_observations"));
    LandmarkMap initial;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      initial = local ? served : initial_map_;
    }
    std::map<std::string, LandmarkType> types = initial.landmark_types;
    try {
      const map::MapBuildResult result = map::BuildMap(
          frames, rigs, types, options, initial.landmarks.empty() ? nullptr : &initial);
      LandmarkMap built = result.optimized;
      built.frame_id = initial.frame_id;
      const std::string path = p.Get<std::string>("map_file");
      SaveLandmarkMapKeepingBackup(built, path);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        watched_ = FileStamp(path);
      }
      Publish(built, ContentHash(ReadFile(path)));
      std::lock_guard<std::mutex> lock(mutex_);
      ++rebuilds_;
      local_updates_ += local;
      since_global_ = local ? since_global_ + 1 : 0;
      last_report_ = (local ? "local update: " : "global: ") + result.summary.BriefReport();
    } catch (const InputError& e) {
      // Not enough yet (no frame with the reference, ...): try again with more frames.
      std::lock_guard<std::mutex> lock(mutex_);
      last_error_ = e.what();
    }
  }

  // The frame without the observations that disagree with the map served (the gate is
  // made again when that map or the rigs change). Called with mutex_ held.
  map::GatedFrame Gate(const map::FrameObservation& frame, int min_observations) {
    if (gate_map_.landmarks.empty()) return {frame, {}};  // a new map: nothing to agree with
    if (!gate_ || gate_rigs_ != rigs_.size()) {
      map::GateOptions options;
      options.min_observations = min_observations;
      gate_.emplace(gate_map_, rigs_, options);
      gate_rigs_ = rigs_.size();
    }
    return gate_->Apply(frame);
  }

  std::optional<dds::Publisher<zenith_msgs_msg_dds__LandmarkMap_>> maps_out_;
  LandmarkMap initial_map_;
  LandmarkMap gate_map_;                      // the map served: what observations must agree with
  std::optional<map::ObservationGate> gate_;  // for gate_map_ and the first gate_rigs_ rigs
  std::size_t gate_rigs_ = 0;
  std::uint64_t gated_ = 0;
  std::string last_gated_;
  std::optional<CameraModel> fallback_camera_;  // the `calibration` file, if given
  RobotConfig fallback_robot_;                  // the `robot` file
  mutable std::mutex mutex_;
  std::vector<std::unique_ptr<Robot>> robots_;      // the worker's (the status reads them)
  std::vector<map::CameraRig> rigs_;                // every camera rig frames_ refer to
  std::deque<map::FrameObservation> frames_;        // keyframes, oldest first
  std::optional<map::KeyframeSelector> keyframes_;  // none: every frame is kept
  std::uint64_t frames_received_ = 0, frames_redundant_ = 0, frames_dropped_ = 0;
  std::uint64_t frames_without_camera_ = 0;
  std::atomic<std::int64_t> pending_{0};
  bool rebuild_asked_ = false;  // with mutex_
  std::condition_variable rebuild_wake_;
  std::atomic<bool> rebuilding_{false};
  double last_rebuild_s_ = 0.0, last_local_update_s_ = 0.0;  // global solve, local update
  std::uint64_t local_updates_ = 0;
  std::int64_t since_global_ = 0;  // rebuilds since the last global solve
  std::uint32_t version_ = 0;
  std::uint64_t published_hash_ = 0;                 // of the map file last published
  std::pair<std::int64_t, std::uintmax_t> watched_;  // the map file's stamp, last seen
  int landmarks_ = 0;
  std::uint64_t rebuilds_ = 0, bad_samples_ = 0;
  std::string last_report_, last_error_;
  // Last, so that it is destroyed first: a component destroyed while active joins its
  // thread before the members the thread uses go.
  runtime::Worker worker_;     // intake
  runtime::Worker rebuilder_;  // the background solve
  runtime::Worker watcher_;    // from configure to cleanup
};

}  // namespace zenith::components

ZENITH_REGISTER_COMPONENT(zenith::components::MapperComponent, "zenith::MapperComponent")

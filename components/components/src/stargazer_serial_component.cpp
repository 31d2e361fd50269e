// StarGazerSerialComponent: Zenith as a Hagisonic StarGazer on a serial line
// (STARGAZER_SERIAL.md), so robot software written for that sensor runs unchanged. A shell
// around zenith/stargazer/emulator.hpp: fixes come from the LocalizerComponent in the same
// container (input: channel) or from a robot's pose topic (input: dds, for `zenith
// stargazer` next to a running robot); bytes go to a serial device or a pseudo-terminal
// (zenith/serial/serial_port.hpp). Its thread never blocks on the line, so it never holds
// up the localizer, and it never writes half a frame.
#include <unistd.h>

#include <chrono>
#include <iostream>
#include <mutex>
#include <sstream>

#include "localization_output.hpp"
#include "zenith/geometry/robot_config.hpp"
#include "zenith/io/error.hpp"
#include "zenith/map/map_update.hpp"
#include "zenith/messages/messages.hpp"
#include "zenith/messages/topics.hpp"
#include "zenith/runtime/component.hpp"
#include "zenith/runtime/worker.hpp"
#include "zenith/serial/serial_port.hpp"
#include "zenith/stargazer/emulator.hpp"
#include "zenith/stargazer/parameters_file.hpp"
#include "zenith/stats/log_histogram.hpp"

namespace zenith::components {

class StarGazerSerialComponent final : public runtime::Component {
 public:
  explicit StarGazerSerialComponent(std::string name) : Component(std::move(name)) {
    auto& p = parameters();
    const stargazer::EmulatorOptions defaults;
    p.Declare({"device", std::string("pty:/tmp/zenith-stargazer"),
               "serial device (/dev/ttyUSB0), or pty:PATH for a pseudo-terminal linked at PATH"});
    p.Declare(runtime::ParameterSpec("baud_rate", std::int64_t{115200},
                                     "line rate at start, unless parameters_file holds a BaudRate")
                  .OneOf({14400, 19200, 38400, 57600, 115200}));
    p.Declare({"parameters_file", std::string(""),
               "the sensor's flash: committed parameters kept here (written atomically) and "
               "taken back at start; empty: they last as long as the process"});
    p.Declare(runtime::ParameterSpec(
                  "dialect", std::string("two_id"),
                  "result frames: two_id (firmware 03.x, ~^1/~^2) or single_id (2.09, ~^I)")
                  .OneOf({"two_id", "single_id"}));
    p.Declare(
        runtime::ParameterSpec("angle_sign", std::int64_t{-1},
                               "ANGLE = angle_sign * yaw: -1 clockwise as the real sensor, +1 for "
                               "maru-n/pyStargazer")
            .OneOf({-1, 1}));
    p.Declare({"rate_hz", defaults.rate_hz, "measurement cycles per second", 1.0, 100.0});
    p.Declare({"version", std::string(""),
               "what a read of Version answers (empty: the dialect's firmware)"});
    p.Declare({"flash_delay_s", defaults.flash_delay_s,
               "SetEnd and Reset: seconds until ParameterUpdate", 0.0, 1.5});
    p.Declare(
        {"height_calc_s", defaults.height_calc_s, "HeightCalc: seconds of Z frames", 0.1, 60.0});
    p.Declare(runtime::ParameterSpec(
                  "input", std::string("channel"),
                  "channel (the LocalizerComponent of this container) or dds (the robot's pose "
                  "topic and the map topic)")
                  .OneOf({"channel", "dds"}));
    p.Declare({"channel", std::string("localization"), "input channel: its name"});
    p.Declare({"robot", std::string(""),
               "input dds: robot file with the camera mount (empty: at the base origin)"});
    p.Declare({"map", std::string(""),
               "input dds: landmark map file; empty: the map on rt/zenith/landmark_map"});
  }

  std::string Fault() const override { return worker_.error(); }
  runtime::StatusReport Status() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    runtime::StatusReport s(port_description_ + ", " + parameters().Get<std::string>("dialect") +
                            (calculating_ ? ", calculating" : ", stopped"));
    s.Set("rate_hz", parameters().Get<double>("rate_hz"))
        .Set("calculating", calculating_)
        .Set("results", counters_.results)
        .Set("dead_zones", counters_.dead_zones)
        .Set("commands_accepted", counters_.accepted)
        .Set("commands_ignored", counters_.ignored)
        .Set("commands_invalid_values", counters_.invalid_values)
        .Set("malformed_frames", frames_discarded_)
        .Set("dropped_no_reader", port_counters_.dropped_unread)
        .Set("dropped_line_full", port_counters_.dropped_full)
        .Set("fixes", fixes_)
        .Set("bad_samples", bad_samples_)
        .Set("lines_lost", lines_lost_)
        .Set("latency_p50_ms", latency_ms_.Quantile(0.5))
        .Set("latency_p99_ms", latency_ms_.Quantile(0.99))
        .SetIfAny("last", last_log_);
    return s;
  }

 protected:
  bool ValidateParameters(std::string* why) const override {
    std::string options_why;
    if (!Options().IsValid(&options_why)) {
      *why = "StarGazer emulator: " + options_why;
      return false;
    }
    return true;
  }

  runtime::Result OnActivate(std::string* why) override {
    const auto& p = parameters();
    try {
      emulator_.emplace(Options(), stargazer::Clock::now());
      int baud = static_cast<int>(p.Get<std::int64_t>("baud_rate"));
      parameters_file_ = p.Get<std::string>("parameters_file");
      if (!parameters_file_.empty() && access(parameters_file_.c_str(), F_OK) == 0) {
        // As a sensor powers on: its stored parameters, its stored line rate.
        for (const auto& refused : emulator_->Restore(stargazer::LoadParameters(parameters_file_)))
          std::cerr << name() << ": " << parameters_file_ << ": " << refused << std::endl;
        baud = emulator_->baud_rate();
      }
      saved_commits_ = emulator_->commits();
      port_ = serial::SerialPort::Open(p.Get<std::string>("device"), baud);
      device_ = p.Get<std::string>("device");
      if (p.Get<std::string>("input") == "channel") {
        fixes_in_ = context()
                        .channels->Get<LocalizationOutput>(p.Get<std::string>("channel"))
                        ->Subscribe(4);
      } else {
        const std::string& ns = context().ros_namespace;
        T_base_camera_ = LoadRobotConfigOrDefault(p.Get<std::string>("robot")).T_base_camera;
        poses_in_.emplace(participant(), dds::RosTopicName(ns, messages::topics::kPose),
                          dds::QosProfile::kState);
        if (const auto file = p.Get<std::string>("map"); !file.empty()) {
          dds_map_ = std::make_shared<const LandmarkMap>(LoadLandmarkMap(file));
        } else {
          maps_in_.emplace(participant(), dds::RosTopicName("", messages::topics::kMap),
                           dds::QosProfile::kMap);
        }
        emulator_->SetMap(dds_map_);
      }
    } catch (const InputError& e) {
      *why = e.what();
      Release();
      return runtime::Result::kFailure;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      port_description_ = port_->Describe();
    }
    std::cerr << name() << ": StarGazer (" << p.Get<std::string>("dialect") << ") on "
              << port_->Describe() << std::endl;
    worker_.Start([this](const auto& stop) { Run(stop); });
    return runtime::Result::kSuccess;
  }

  runtime::Result OnDeactivate(std::string*) override {
    worker_.Stop();
    Release();
    return runtime::Result::kSuccess;
  }

  runtime::Result OnShutdown(std::string* why) override { return OnDeactivate(why); }

 private:
  stargazer::EmulatorOptions Options() const {
    const auto& p = parameters();
    stargazer::EmulatorOptions o;
    // "dialect" is declared one of the names ParseDialect knows.
    o.dialect = *stargazer::ParseDialect(p.Get<std::string>("dialect"));
    o.angle_sign = p.Get<std::int64_t>("angle_sign") < 0 ? -1.0 : 1.0;
    o.rate_hz = p.Get<double>("rate_hz");
    o.version = p.Get<std::string>("version");
    o.flash_delay_s = p.Get<double>("flash_delay_s");
    o.height_calc_s = p.Get<double>("height_calc_s");
    return o;
  }

  void Release() {
    fixes_in_.reset();
    poses_in_.reset();
    maps_in_.reset();
    dds_map_.reset();
    emulator_.reset();
    port_.reset();  // removes the pty's link
  }

  void Run(const std::atomic<bool>& stop) {
    while (!stop) {
      // Wait for a fix (at most 2 ms: host bytes are answered within 20 ms of their ETX).
      TakeFixes(std::chrono::milliseconds(2));
      if (!port_ && !Reopen()) continue;
      std::string bytes;
      try {
        bytes = port_->Read(std::chrono::milliseconds(0));
      } catch (const InputError& e) {
        LineLost(e.what());
        continue;
      }
      const auto now = stargazer::Clock::now();
      if (!bytes.empty()) emulator_->Receive(bytes, now);
      for (const stargazer::Outgoing& out : emulator_->Poll(now)) {
        const bool written = port_->WriteFrame(out.bytes, out.measurement);
        if (written && out.frame_time_ns > 0) {
          std::lock_guard<std::mutex> lock(mutex_);
          latency_ms_.Add(static_cast<double>(messages::NowNs() - out.frame_time_ns) * 1e-6);
        }
        if (out.baud_after) {
          try {
            port_->SetBaudRate(out.baud_after);
          } catch (const InputError& e) {
            BadSample(e.what());  // the device refuses the rate: it stays at the old one
            std::cerr << name() << ": " << e.what() << std::endl;
          }
        }
      }
      port_->Flush();
      std::vector<std::string> log = emulator_->TakeLog();
      if (!parameters_file_.empty() && emulator_->commits() != saved_commits_) {
        saved_commits_ = emulator_->commits();
        try {
          stargazer::SaveParameters(parameters_file_, emulator_->Stored());
        } catch (const InputError& e) {
          log.push_back(std::string("parameters not saved: ") + e.what());
        }
      }
      for (const auto& line : log) std::cerr << name() << ": " << line << std::endl;
      std::lock_guard<std::mutex> lock(mutex_);
      counters_ = emulator_->counters();
      frames_discarded_ = emulator_->framing().Discarded();
      port_counters_ = port_->counters();
      calculating_ = emulator_->calculating();
      if (!log.empty()) last_log_ = log.back();
    }
  }

  // The device went away (a USB adapter unplugged): the emulator keeps its state and keeps
  // taking fixes, and the device is opened again every second until it is back.
  void LineLost(const std::string& why) {
    port_.reset();
    next_reopen_ = std::chrono::steady_clock::now() + std::chrono::seconds(1);
    std::cerr << name() << ": " << why << "; reopening every second" << std::endl;
    std::lock_guard<std::mutex> lock(mutex_);
    ++lines_lost_;
    port_description_ = device_ + " (gone, reopening)";
    last_log_ = why;
  }

  bool Reopen() {
    if (std::chrono::steady_clock::now() < next_reopen_) return false;
    next_reopen_ = std::chrono::steady_clock::now() + std::chrono::seconds(1);
    try {
      port_ = serial::SerialPort::Open(device_, emulator_->baud_rate());
    } catch (const InputError&) {
      return false;
    }
    std::cerr << name() << ": " << port_->Describe() << " is back" << std::endl;
    std::lock_guard<std::mutex> lock(mutex_);
    port_description_ = port_->Describe();
    return true;
  }

  void Offer(const localize::RobotPose* pose, std::int64_t frame_time_ns) {
    stargazer::SensorFix fix;
    fix.received = stargazer::Clock::now();
    fix.frame_time_ns = frame_time_ns;
    if (pose) {
      fix.located = true;
      fix.T_world_camera = pose->T_world_camera;
      fix.landmark_ids = pose->landmarks_used;
    }
    emulator_->Offer(std::move(fix));
    std::lock_guard<std::mutex> lock(mutex_);
    ++fixes_;
  }

  void TakeFixes(std::chrono::milliseconds wait) {
    if (fixes_in_) {
      for (auto next = fixes_in_->Pop(wait); next; next = fixes_in_->Pop({})) {
        const LocalizationOutput& out = **next;
        emulator_->SetMap(out.map);
        Offer(out.pose ? &*out.pose : nullptr, out.frame_time_ns);
      }
      return;
    }
    if (maps_in_) {
      maps_in_->TakeEach([&](const zenith_msgs_msg_dds__LandmarkMap_& m, const dds_sample_info_t&) {
        try {
          LandmarkMap offered = messages::ParseMap(m);
          const map::MapOffer offer{&offered, m.map_id ? m.map_id : "", m.version, m.replace};
          const map::MapDecision decision =
              map::DecideMapUpdate({dds_map_.get(), dds_map_id_, dds_map_version_}, offer);
          if (decision.verdict != map::MapVerdict::kTake) return;
          dds_map_ = std::make_shared<const LandmarkMap>(std::move(offered));
          dds_map_id_ = offer.map_id;
          dds_map_version_ = offer.version;
          emulator_->SetMap(dds_map_);
        } catch (const InputError& e) {
          BadSample(std::string("map rejected: ") + e.what());
        }
      });
    }
    if (!poses_in_->Wait(wait)) return;
    poses_in_->TakeEach([&](const zenith_msgs_msg_dds__Pose_& m, const dds_sample_info_t&) {
      try {
        const localize::RobotPose pose = messages::ParsePose(m, T_base_camera_);
        Offer(&pose, pose.time_ns);
      } catch (const InputError& e) {
        BadSample(std::string("pose rejected: ") + e.what());
      }
    });
  }

  // A bad input (a sample, a rate the device refuses): counted and kept for the status.
  void BadSample(const std::string& what) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++bad_samples_;
    last_log_ = what;
  }

  // Set up in activate, used by the worker only.
  std::unique_ptr<serial::SerialPort> port_;
  std::optional<stargazer::Emulator> emulator_;
  std::string parameters_file_;
  std::uint64_t saved_commits_ = 0;
  std::string device_;
  std::chrono::steady_clock::time_point next_reopen_{};
  std::shared_ptr<runtime::Channel<LocalizationOutput>::Subscription> fixes_in_;
  std::optional<dds::Subscriber<zenith_msgs_msg_dds__Pose_>> poses_in_;
  std::optional<dds::Subscriber<zenith_msgs_msg_dds__LandmarkMap_>> maps_in_;
  std::shared_ptr<const LandmarkMap> dds_map_;
  std::string dds_map_id_;
  std::uint32_t dds_map_version_ = 0;
  Eigen::Isometry3d T_base_camera_ = Eigen::Isometry3d::Identity();
  // Shared with Status().
  mutable std::mutex mutex_;
  std::string port_description_ = "not open";
  stargazer::EmulatorCounters counters_;
  serial::PortCounters port_counters_;
  std::uint64_t frames_discarded_ = 0, fixes_ = 0, bad_samples_ = 0, lines_lost_ = 0;
  bool calculating_ = true;
  std::string last_log_;
  stats::LogHistogram latency_ms_{0.01, 10000.0};
  // Last, so that it is destroyed first.
  runtime::Worker worker_;
};

}  // namespace zenith::components

ZENITH_REGISTER_COMPONENT(zenith::components::StarGazerSerialComponent,
                          "zenith::StarGazerSerialComponent")

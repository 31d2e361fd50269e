// CalibrationComponent: camera calibration on request, from the frames the camera
// component shares in-process.
//
// Requests (rt/<ns>/zenith/calibration_request), each answered on
// rt/<ns>/zenith/calibration_result with the same request id:
//   start   pattern, rows, cols, square_m, views (0: capture on request only), fix_aspect, k3
//   capture the next frame in which the whole pattern is found becomes a view
//   finish  calibrate from the views, write the calibration file, answer with the result
//   cancel  drop the session
// With views > 0, frames with the pattern are taken automatically (at most one per
// `min_interval_s`) and the session finishes by itself after that many views. A request
// that cannot be carried out gets ok = false and the reason; the component carries on.
#include <chrono>
#include <cmath>
#include <deque>
#include <mutex>
#include <opencv2/core.hpp>
#include <sstream>

#include "frame_input.hpp"
#include "zenith/calib/calibration.hpp"
#include "zenith/io/error.hpp"
#include "zenith/messages/messages.hpp"
#include "zenith/messages/topics.hpp"
#include "zenith/runtime/component.hpp"
#include "zenith/runtime/worker.hpp"

namespace zenith::components {

class CalibrationComponent final : public runtime::Component {
 public:
  explicit CalibrationComponent(std::string name) : Component(std::move(name)) {
    auto& p = parameters();
    p.Declare({"output_file", std::string(""), "where the calibration (camera_info YAML) goes"});
    p.Declare({"camera_name", std::string("camera"), "camera_name written into the file"});
    p.Declare(runtime::ParameterSpec(
                  "frames", std::string("channel"),
                  "channel (in-process from a CameraComponent) or dds (rt/<ns>/zenith/image)")
                  .OneOf({"channel", "dds"}));
    p.Declare({"channel", std::string("frames"), "in-process channel to read frames from"});
    p.Declare(
        {"min_interval_s", 0.5, "automatic capture: at most one view per interval", 0.0, 60.0});
    p.Declare({"max_views", std::int64_t{100}, "views a session may collect", 3.0, 1000.0});
  }

  std::string Fault() const override { return worker_.error(); }
  runtime::StatusReport Status() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    runtime::StatusReport s(session_ ? "session " + std::to_string(session_->request_id) + ": " +
                                           std::to_string(session_->views.size()) + " views"
                                     : std::string("idle"));
    if (session_)
      s.Set("session", session_->request_id).Set("session_views", session_->views.size());
    s.Set("results", results_)
        .Set("requests_rejected", rejected_)
        .Set("requests_lost", requests_lost_);
    return s;
  }

 protected:
  bool ValidateParameters(std::string* why) const override {
    if (parameters().Get<std::string>("output_file").empty()) {
      *why = "parameter 'output_file': where should the calibration be written?";
      return false;
    }
    return true;
  }

  runtime::Result OnConfigure(std::string* why) override {
    const std::string& ns = context().ros_namespace;
    requests_in_.emplace(participant(),
                         dds::RosTopicName(ns, messages::topics::kCalibrationRequest),
                         dds::QosProfile::kCommand);
    results_out_.emplace(participant(), dds::RosTopicName(ns, messages::topics::kCalibrationResult),
                         dds::QosProfile::kCommand);
    try {
      frames_in_.emplace(*this, parameters().Get<std::string>("frames"),
                         parameters().Get<std::string>("channel"), 1);
    } catch (const InputError& e) {
      *why = e.what();
      return runtime::Result::kFailure;
    }
    return runtime::Result::kSuccess;
  }

  runtime::Result OnActivate(std::string*) override {
    worker_.Start([this](const auto& stop) { Run(stop); });
    return runtime::Result::kSuccess;
  }

  runtime::Result OnDeactivate(std::string*) override {
    worker_.Stop();
    std::lock_guard<std::mutex> lock(mutex_);
    session_.reset();
    return runtime::Result::kSuccess;
  }

  runtime::Result OnCleanup(std::string*) override {
    requests_in_.reset();
    results_out_.reset();
    frames_in_.reset();
    return runtime::Result::kSuccess;
  }

  runtime::Result OnShutdown(std::string* why) override {
    OnDeactivate(why);
    return OnCleanup(why);
  }

 private:
  struct Session {
    std::uint64_t request_id = 0;
    calib::Board board;
    calib::CalibrationOptions options;
    int target_views = 0;
    int width = 0, height = 0;
    std::vector<calib::View> views;
    int captures_wanted = 0;  // capture requests not yet served
    std::deque<std::uint64_t> capture_ids;
    std::chrono::steady_clock::time_point last_view{};
  };

  void Answer(const messages::CalibrationOutcome& outcome) {
    messages::CalibrationResultMessage message(outcome);
    results_out_->Write(message.get());
    std::lock_guard<std::mutex> lock(mutex_);
    ++results_;
    if (!outcome.ok) ++rejected_;
  }
  void Refuse(std::uint64_t request_id, const std::string& why) {
    messages::CalibrationOutcome outcome;
    outcome.request_id = request_id;
    outcome.error = why;
    Answer(outcome);
  }

  void Handle(const messages::CalibrationRequest& r) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (r.command == "start") {
      if (session_) {
        lock.unlock();
        return Refuse(r.request_id, "a session (request " + std::to_string(session_->request_id) +
                                        ") is running: finish or cancel it first");
      }
      Session s;
      s.request_id = r.request_id;
      const auto pattern = calib::ParsePattern(r.pattern);
      if (!pattern) {
        lock.unlock();
        return Refuse(r.request_id, std::string("pattern: expected ") + calib::kPatternNames +
                                        ", got '" + r.pattern + "'");
      }
      s.board.pattern = *pattern;
      s.board.rows = r.rows;
      s.board.cols = r.cols;
      s.board.square_m = r.square_m;
      std::string why;
      const auto max_views = parameters().Get<std::int64_t>("max_views");
      if (!s.board.IsValid(&why)) {
        lock.unlock();
        return Refuse(r.request_id, why);
      }
      if (r.views < 0 || r.views > max_views || (r.views > 0 && r.views < 3)) {
        lock.unlock();
        return Refuse(r.request_id, "views: expected 0 (capture on request) or 3 to " +
                                        std::to_string(max_views) + ", got " +
                                        std::to_string(r.views));
      }
      s.target_views = r.views;
      s.options.fix_aspect_ratio = r.fix_aspect;
      s.options.estimate_k3 = r.k3;
      session_ = std::move(s);
      lock.unlock();
      messages::CalibrationOutcome ack;
      ack.request_id = r.request_id;
      ack.ok = true;
      return Answer(ack);
    }
    if (r.command != "capture" && r.command != "finish" && r.command != "cancel") {
      lock.unlock();
      return Refuse(r.request_id,
                    "command: expected start, capture, finish or cancel, got '" + r.command + "'");
    }
    if (!session_) {
      lock.unlock();
      return Refuse(r.request_id, r.command + ": no calibration session (send start first)");
    }
    if (r.command == "capture") {
      session_->capture_ids.push_back(r.request_id);
      return;
    }
    if (r.command == "cancel") {
      session_.reset();
      lock.unlock();
      messages::CalibrationOutcome ack;
      ack.request_id = r.request_id;
      ack.ok = true;
      return Answer(ack);
    }
    Session s = std::move(*session_);
    session_.reset();
    lock.unlock();
    Finish(s, r.request_id);
  }

  void Finish(const Session& s, std::uint64_t request_id) {
    messages::CalibrationOutcome outcome;
    outcome.request_id = request_id;
    outcome.views_used = static_cast<int>(s.views.size());
    if (s.views.size() < 3) {
      outcome.error = "finish: " + std::to_string(s.views.size()) +
                      " views collected, at least three are needed";
      return Answer(outcome);
    }
    try {
      const calib::CalibrationResult result =
          calib::Calibrate(s.board, s.views, s.width, s.height, s.options);
      const auto path = parameters().Get<std::string>("output_file");
      calib::SaveCalibration(result, parameters().Get<std::string>("camera_name"), path);
      outcome.ok = true;
      outcome.camera = result.camera;
      outcome.camera.name = parameters().Get<std::string>("camera_name");
      outcome.rms_px = result.summary.rms_px;
      outcome.views_used = result.summary.views_used;
      outcome.calibration_file = path;
    } catch (const InputError& e) {
      outcome.error = e.what();
    }
    Answer(outcome);
  }

  // One frame for the running session: a view when wanted and the pattern is there.
  void Offer(const camera::Frame& frame) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!session_) return;
    Session& s = *session_;
    const auto now = std::chrono::steady_clock::now();
    const bool automatic =
        s.target_views > 0 && now - s.last_view >= std::chrono::duration<double>(
                                                       parameters().Get<double>("min_interval_s"));
    if (!automatic && s.capture_ids.empty()) return;
    const calib::Board board = s.board;
    lock.unlock();
    cv::Mat grey = frame.image;
    if (grey.depth() != CV_8U) grey.convertTo(grey, CV_8U, 255.0 / 65535.0);
    const auto points = calib::DetectPattern(grey, board);
    lock.lock();
    if (!session_) return;
    Session& t = *session_;
    if (t.width != 0 && (t.width != grey.cols || t.height != grey.rows)) return;
    std::optional<std::uint64_t> capture;
    if (!t.capture_ids.empty()) {
      capture = t.capture_ids.front();
      t.capture_ids.pop_front();
    }
    const bool taken = points && !calib::SameAsTakenView(*points, t.views, grey.cols, grey.rows);
    if (taken) {
      t.width = grey.cols, t.height = grey.rows;
      t.views.push_back({"frame " + std::to_string(frame.sequence), *points});
      t.last_view = now;
    }
    const int views = static_cast<int>(t.views.size());
    const bool done = t.target_views > 0 && views >= t.target_views;
    Session finished;
    if (done) {
      finished = std::move(t);
      session_.reset();
    }
    lock.unlock();
    if (capture) {
      messages::CalibrationOutcome reply;
      reply.request_id = *capture;
      reply.ok = taken;
      reply.views_used = views;
      if (!points) reply.error = "capture: the whole pattern is not in the frame";
      if (points && !taken) reply.error = "capture: the board has not moved since another view";
      Answer(reply);
    }
    if (done) Finish(finished, finished.request_id);
  }

  void Run(const std::atomic<bool>& stop) {
    while (!stop) {
      requests_in_->TakeEach(
          [&](const zenith_msgs_msg_dds__CalibrationRequest_& m, const dds_sample_info_t&) {
            Handle(messages::ParseCalibrationRequest(m));
          },
          1024);
      const std::uint64_t lost = requests_in_->Lost();
      {
        std::lock_guard<std::mutex> lock(mutex_);
        requests_lost_ = lost;
      }
      if (const auto frame = frames_in_->Next(std::chrono::milliseconds(20), [](const auto&) {}))
        Offer(*frame);
    }
  }

  std::optional<dds::Subscriber<zenith_msgs_msg_dds__CalibrationRequest_>> requests_in_;
  std::optional<dds::Publisher<zenith_msgs_msg_dds__CalibrationResult_>> results_out_;
  std::optional<FrameInput> frames_in_;
  mutable std::mutex mutex_;
  std::uint64_t requests_lost_ = 0;
  std::optional<Session> session_;
  std::uint64_t results_ = 0, rejected_ = 0;
  // Last, so that it is destroyed first: a component destroyed while active joins its
  // thread before the members the thread uses go.
  runtime::Worker worker_;
};

}  // namespace zenith::components

ZENITH_REGISTER_COMPONENT(zenith::components::CalibrationComponent, "zenith::CalibrationComponent")

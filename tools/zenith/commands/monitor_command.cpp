// zenith monitor: a client of a running system, like any other. Subscribes the robot's
// poses (and, from a simulated camera, the ground truth), prints pose, error and rate
// once a second, then an accuracy summary; draws the trajectory (SVG and PNG).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "commands.hpp"
#include "dds_cli.hpp"
#include "json.hpp"
#include "zenith/io/error.hpp"
#include "zenith/io/files.hpp"
#include "zenith/messages/messages.hpp"
#include "zenith/messages/topics.hpp"
#include "zenith/runtime/memory.hpp"
#include "zenith/stats/log_histogram.hpp"

namespace zenith::cli {

namespace {

using Clock = std::chrono::steady_clock;
std::atomic<bool> g_interrupted{false};
extern "C" void OnInterrupt(int) { g_interrupted = true; }

struct PlanarPose {
  double x = 0, y = 0, yaw = 0;
};

double WrapAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

// A path for the figure in bounded memory: every `stride`-th point, the stride doubling
// (and every other point kept) whenever 4,096 points are held: plenty for a figure, and
// full (96 kB) within 41 s at 100 poses/s, so that its filling is not mistaken for growth.
class DecimatedPath {
 public:
  void Add(const PlanarPose& p) {
    if (seen_++ % stride_ != 0) return;
    points_.push_back(p);
    if (points_.size() < kMaxPoints) return;
    std::size_t kept = 0;
    for (std::size_t i = 0; i < points_.size(); i += 2) points_[kept++] = points_[i];
    points_.resize(kept);
    stride_ *= 2;
  }
  const std::vector<PlanarPose>& points() const { return points_; }

 private:
  static constexpr std::size_t kMaxPoints = 4096;
  std::vector<PlanarPose> points_;
  std::uint64_t seen_ = 0, stride_ = 1;
};

// What the monitor keeps of a run, in memory that does not grow with its length.
struct Track {
  DecimatedPath truth, estimate;  // matched pairs, in time order
  DecimatedPath unmatched_estimates;
  stats::LogHistogram error_m, error_yaw_rad, latency_ms;
  double last_error_m = NAN;
  std::vector<MapLandmark> landmarks;
  std::uint64_t poses = 0, truths = 0;
};

// The trajectory figure: ground truth, estimate and landmarks, in map coordinates.
class Plot {
 public:
  explicit Plot(const Track& t) : track_(t) {
    const auto grow = [&](double x, double y) {
      x0_ = std::min(x0_, x), x1_ = std::max(x1_, x), y0_ = std::min(y0_, y),
      y1_ = std::max(y1_, y);
    };
    for (const auto& p : t.truth.points()) grow(p.x, p.y);
    for (const auto& p : t.estimate.points()) grow(p.x, p.y);
    for (const auto& p : t.unmatched_estimates.points()) grow(p.x, p.y);
    for (const auto& l : t.landmarks) grow(l.x_m, l.y_m);
    if (x0_ > x1_) x0_ = y0_ = 0, x1_ = y1_ = 1;
    x0_ -= 0.5, y0_ -= 0.5, x1_ += 0.5, y1_ += 0.5;
    scale_ = std::min((kWidth - 2 * kMargin) / (x1_ - x0_), (kHeight - 2 * kMargin) / (y1_ - y0_));
  }

  std::string Svg(const std::string& title) const {
    std::ostringstream s;
    s << std::fixed << std::setprecision(1);
    s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << kWidth << "\" height=\"" << kHeight
      << "\" viewBox=\"0 0 " << kWidth << " " << kHeight << "\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      << "<text x=\"" << kMargin << "\" y=\"24\" font-family=\"sans-serif\" font-size=\"16\">"
      << title << "</text>\n";
    for (double gx = std::ceil(x0_); gx <= x1_; gx += 1.0)
      s << "<line x1=\"" << U(gx) << "\" y1=\"" << V(y0_) << "\" x2=\"" << U(gx) << "\" y2=\""
        << V(y1_) << "\" stroke=\"#e0e0e0\"/>\n<text x=\"" << U(gx) << "\" y=\"" << V(y0_) + 16
        << "\" font-family=\"sans-serif\" font-size=\"11\" text-anchor=\"middle\">" << gx
        << "</text>\n";
    for (double gy = std::ceil(y0_); gy <= y1_; gy += 1.0)
      s << "<line x1=\"" << U(x0_) << "\" y1=\"" << V(gy) << "\" x2=\"" << U(x1_) << "\" y2=\""
        << V(gy) << "\" stroke=\"#e0e0e0\"/>\n<text x=\"" << U(x0_) - 6 << "\" y=\"" << V(gy) + 4
        << "\" font-family=\"sans-serif\" font-size=\"11\" text-anchor=\"end\">" << gy
        << "</text>\n";
    const auto polyline = [&](const std::vector<PlanarPose>& poses, const char* colour,
                              double width) {
      if (poses.empty()) return;
      s << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"" << width
        << "\" points=\"";
      for (const auto& p : poses) s << U(p.x) << "," << V(p.y) << " ";
      s << "\"/>\n";
    };
    polyline(track_.truth.points(), "#222222", 3.0);
    polyline(track_.estimate.points(), "#d62728", 1.2);
    for (const auto& l : track_.landmarks) {
      s << "<rect x=\"" << U(l.x_m) - 5 << "\" y=\"" << V(l.y_m) - 5
        << "\" width=\"10\" height=\"10\" fill=\"#1f77b4\"/>\n<text x=\"" << U(l.x_m) + 8
        << "\" y=\"" << V(l.y_m) - 8 << "\" font-family=\"sans-serif\" font-size=\"11\">" << l.id
        << "</text>\n";
    }
    const double lx = kWidth - kMargin - 170, ly = 20;
    s << "<line x1=\"" << lx << "\" y1=\"" << ly << "\" x2=\"" << lx + 30 << "\" y2=\"" << ly
      << "\" stroke=\"#222222\" stroke-width=\"3\"/><text x=\"" << lx + 36 << "\" y=\"" << ly + 4
      << "\" font-family=\"sans-serif\" font-size=\"12\">ground truth</text>\n"
      << "<line x1=\"" << lx << "\" y1=\"" << ly + 18 << "\" x2=\"" << lx + 30 << "\" y2=\""
      << ly + 18 << "\" stroke=\"#d62728\" stroke-width=\"1.2\"/><text x=\"" << lx + 36 << "\" y=\""
      << ly + 22 << "\" font-family=\"sans-serif\" font-size=\"12\">estimate</text>\n"
      << "<rect x=\"" << lx + 10 << "\" y=\"" << ly + 31 << "\" width=\"10\" height=\"10\" "
      << "fill=\"#1f77b4\"/><text x=\"" << lx + 36 << "\" y=\"" << ly + 40
      << "\" font-family=\"sans-serif\" font-size=\"12\">landmarks</text>\n"
      << "<text x=\"" << kWidth / 2 << "\" y=\"" << kHeight - 8
      << "\" font-family=\"sans-serif\" font-size=\"12\" text-anchor=\"middle\">x (m), map frame"
      << "</text>\n</svg>\n";
    return s.str();
  }

  cv::Mat Png(const std::string& title) const {
    cv::Mat image(kHeight, kWidth, CV_8UC3, cv::Scalar(255, 255, 255));
    const auto pt = [&](double x, double y) {
      return cv::Point(static_cast<int>(std::lround(U(x))), static_cast<int>(std::lround(V(y))));
    };
    for (double gx = std::ceil(x0_); gx <= x1_; gx += 1.0) {
      cv::line(image, pt(gx, y0_), pt(gx, y1_), cv::Scalar(224, 224, 224), 1);
      cv::putText(image, std::to_string(static_cast<int>(gx)), pt(gx, y0_) + cv::Point(-4, 16),
                  cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    }
    for (double gy = std::ceil(y0_); gy <= y1_; gy += 1.0) {
      cv::line(image, pt(x0_, gy), pt(x1_, gy), cv::Scalar(224, 224, 224), 1);
      cv::putText(image, std::to_string(static_cast<int>(gy)), pt(x0_, gy) + cv::Point(-16, 4),
                  cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    }
    const auto draw = [&](const std::vector<PlanarPose>& poses, cv::Scalar colour, int width) {
      std::vector<cv::Point> points;
      for (const auto& p : poses) points.push_back(pt(p.x, p.y));
      if (points.size() > 1) cv::polylines(image, points, false, colour, width, cv::LINE_AA);
    };
    draw(track_.truth.points(), cv::Scalar(34, 34, 34), 3);
    draw(track_.estimate.points(), cv::Scalar(40, 39, 214), 1);
    for (const auto& l : track_.landmarks) {
      const cv::Point c = pt(l.x_m, l.y_m);
      cv::rectangle(image, c - cv::Point(5, 5), c + cv::Point(5, 5), cv::Scalar(180, 119, 31),
                    cv::FILLED);
      cv::putText(image, std::to_string(l.id), c + cv::Point(8, -8), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                  cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    }
    cv::putText(image, title, cv::Point(static_cast<int>(kMargin), 24), cv::FONT_HERSHEY_SIMPLEX,
                0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    const cv::Point legend(kWidth - static_cast<int>(kMargin) - 170, 20);
    cv::line(image, legend, legend + cv::Point(30, 0), cv::Scalar(34, 34, 34), 3);
    cv::putText(image, "ground truth", legend + cv::Point(36, 4), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    cv::line(image, legend + cv::Point(0, 18), legend + cv::Point(30, 18), cv::Scalar(40, 39, 214),
             1);
    cv::putText(image, "estimate", legend + cv::Point(36, 22), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    return image;
  }

 private:
  static constexpr int kWidth = 900, kHeight = 700;
  static constexpr double kMargin = 50;
  double U(double x) const { return kMargin + (x - x0_) * scale_; }
  double V(double y) const { return kHeight - kMargin - (y - y0_) * scale_; }  // y up
  const Track& track_;
  double x0_ = 1e300, y0_ = 1e300, x1_ = -1e300, y1_ = -1e300, scale_ = 1;
};

PlanarPose FromMessage(const zenith_msgs_msg_dds__Pose_& m) { return {m.x, m.y, m.yaw}; }

int RunMonitor(const ParsedArgs& args) {
  const std::string ns = args.GetOr("namespace", "robot1");
  const double duration_s = args.GetDouble("duration-s", 600);
  const double idle_s = args.GetDouble("idle-exit-s", 3);
  const double wait_first_s = args.GetDouble("wait-first-s", 30);
  if (!(duration_s > 0) || !(idle_s > 0) || !(wait_first_s > 0))
    throw UsageError("--duration-s, --idle-exit-s and --wait-first-s must be positive");
  const bool quiet = args.Has("quiet");
  const auto participant = ParticipantFromArgs(args);
  dds::Subscriber<zenith_msgs_msg_dds__Pose_> poses(
      *participant, dds::RosTopicName(ns, messages::topics::kPose), dds::QosProfile::kState);
  dds::Subscriber<zenith_msgs_msg_dds__Pose_> truths(
      *participant, dds::RosTopicName(ns, messages::topics::kGroundTruth), dds::QosProfile::kState);
  dds::Subscriber<zenith_msgs_msg_dds__LandmarkMap_> maps(
      *participant, dds::RosTopicName("", messages::topics::kMap), dds::QosProfile::kMap);

  struct sigaction action {};
  action.sa_handler = OnInterrupt;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);

  Track track;
  std::map<std::int64_t, PlanarPose> truth_by_stamp, pose_by_stamp;  // awaiting their partner
  constexpr std::int64_t kPartnerWindowNs = 1'000'000'000;
  constexpr std::size_t kMaxWaiting = 2000;
  std::int64_t newest_stamp = std::numeric_limits<std::int64_t>::min();
  const auto match = [&](const PlanarPose& truth, const PlanarPose& pose) {
    track.truth.Add(truth);
    track.estimate.Add(pose);
    track.last_error_m = std::hypot(pose.x - truth.x, pose.y - truth.y);
    track.error_m.Add(track.last_error_m);
    track.error_yaw_rad.Add(std::abs(WrapAngle(pose.yaw - truth.yaw)));
  };
  const auto start = Clock::now();
  auto last_pose = start;
  auto next_report = start + std::chrono::seconds(1);
  std::uint64_t poses_in_second = 0;
  PlanarPose latest;
  std::uint32_t map_version = 0;
  bool seen_pose = false;
  while (!g_interrupted) {
    const auto now = Clock::now();
    if (now - start > std::chrono::duration<double>(duration_s)) break;
    if (seen_pose && now - last_pose > std::chrono::duration<double>(idle_s)) break;
    if (!seen_pose && now - start > std::chrono::duration<double>(wait_first_s)) break;
    poses.Wait(std::chrono::milliseconds(20));
    maps.TakeEach([&](const zenith_msgs_msg_dds__LandmarkMap_& m, const dds_sample_info_t&) {
      try {
        track.landmarks = messages::ParseMap(m).landmarks;
        map_version = m.version;
      } catch (const InputError& e) {
        std::cerr << "monitor: " << e.what() << "\n";
      }
    });
    truths.TakeEach(
        [&](const zenith_msgs_msg_dds__Pose_& m, const dds_sample_info_t&) {
          ++track.truths;
          const std::int64_t stamp = messages::FromStamp(m.header.stamp);
          newest_stamp = std::max(newest_stamp, stamp);
          const auto it = pose_by_stamp.find(stamp);
          if (it != pose_by_stamp.end()) {
            match(FromMessage(m), it->second);
            pose_by_stamp.erase(it);
          } else {
            truth_by_stamp[stamp] = FromMessage(m);
          }
        },
        256);
    poses.TakeEach(
        [&](const zenith_msgs_msg_dds__Pose_& m, const dds_sample_info_t&) {
          const std::int64_t stamp = messages::FromStamp(m.header.stamp);
          track.latency_ms.Add(static_cast<double>(messages::NowNs() - stamp) * 1e-6);
          newest_stamp = std::max(newest_stamp, stamp);
          ++track.poses;
          ++poses_in_second;
          seen_pose = true;
          last_pose = Clock::now();
          latest = FromMessage(m);
          const auto it = truth_by_stamp.find(stamp);
          if (it != truth_by_stamp.end()) {
            match(it->second, latest);
            truth_by_stamp.erase(it);
          } else {
            pose_by_stamp[stamp] = latest;
          }
        },
        256);
    // Partners that never came (frames without a pose, poses before we joined): a pose and
    // its frame's truth arrive within milliseconds, so whatever waited a second longer than
    // the newest stamp is given up (and at most kMaxWaiting wait, whatever the stamps).
    const auto expired = [&](const std::map<std::int64_t, PlanarPose>& waiting) {
      return !waiting.empty() && (waiting.size() > kMaxWaiting ||
                                  newest_stamp - waiting.begin()->first > kPartnerWindowNs);
    };
    while (expired(truth_by_stamp)) truth_by_stamp.erase(truth_by_stamp.begin());
    while (expired(pose_by_stamp)) {
      track.unmatched_estimates.Add(pose_by_stamp.begin()->second);
      pose_by_stamp.erase(pose_by_stamp.begin());
    }
    if (Clock::now() >= next_report) {
      next_report += std::chrono::seconds(1);
      runtime::ReleaseFreedMemory();
      if (!quiet) {
        std::ostringstream line;
        line << std::fixed << std::setprecision(3) << "t " << std::setw(5) << std::setprecision(1)
             << std::chrono::duration<double>(Clock::now() - start).count() << " s  ";
        if (seen_pose) {
          line << std::setprecision(3) << "x " << latest.x << " m  y " << latest.y << " m  yaw "
               << std::setprecision(1) << latest.yaw * 180 / M_PI << " deg  ";
          if (track.error_m.count() > 0)
            line << "error " << std::setprecision(2) << track.last_error_m * 1000 << " mm  ";
          line << poses_in_second << " Hz";
        } else {
          line << "waiting for poses on " << dds::RosTopicName(ns, messages::topics::kPose);
        }
        std::cout << line.str() << "\n" << std::flush;
      }
      poses_in_second = 0;
    }
  }
  for (const auto& [stamp, pose] : pose_by_stamp) track.unmatched_estimates.Add(pose);

  const double elapsed = std::chrono::duration<double>(last_pose - start).count();
  std::ostringstream summary;
  summary << std::fixed << std::setprecision(2);
  summary << "poses " << track.poses << ", matched to ground truth " << track.error_m.count()
          << ", map version " << map_version << " (" << track.landmarks.size() << " landmarks)";
  if (track.error_m.count() > 0) {
    summary << "\nposition error: median " << track.error_m.Quantile(0.5) * 1000 << " mm, p95 "
            << track.error_m.Quantile(0.95) * 1000 << " mm, max " << track.error_m.max() * 1000
            << " mm"
            << "\nheading error: median " << std::setprecision(3)
            << track.error_yaw_rad.Quantile(0.5) * 180 / M_PI << " deg, p95 "
            << track.error_yaw_rad.Quantile(0.95) * 180 / M_PI << " deg";
  }
  if (track.latency_ms.count() > 0)
    summary << std::setprecision(2) << "\nlatency frame -> pose received: p50 "
            << track.latency_ms.Quantile(0.5) << " ms, p99 " << track.latency_ms.Quantile(0.99)
            << " ms";
  std::cout << "summary\n" << summary.str() << "\n";

  if (const auto path = args.GetOptional("json")) {
    const json::Value summary_json = {{"poses", track.poses},
                                      {"matched", track.error_m.count()},
                                      {"map_version", map_version},
                                      {"landmarks", track.landmarks.size()},
                                      {"rate_hz", elapsed > 0 ? track.poses / elapsed : 0},
                                      {"error_median_m", track.error_m.Quantile(0.5)},
                                      {"error_p95_m", track.error_m.Quantile(0.95)},
                                      {"yaw_error_median_rad", track.error_yaw_rad.Quantile(0.5)},
                                      {"latency_p50_ms", track.latency_ms.Quantile(0.5)},
                                      {"latency_p99_ms", track.latency_ms.Quantile(0.99)}};
    WriteFileAtomic(*path, json::Line(summary_json) + "\n");
  }
  if (const auto prefix = args.GetOptional("plot")) {
    const Plot plot(track);
    std::ostringstream title;
    title << std::fixed << std::setprecision(2) << ns << ": " << track.error_m.count()
          << " poses, median error " << track.error_m.Quantile(0.5) * 1000 << " mm";
    WriteFileAtomic(*prefix + ".svg", plot.Svg(title.str()));
    std::vector<unsigned char> png;
    cv::imencode(".png", plot.Png(title.str()), png);
    WriteFileAtomic(*prefix + ".png", std::string(png.begin(), png.end()));
    std::cout << "trajectory plot: " << *prefix << ".svg, " << *prefix << ".png\n";
  }
  if (track.poses < static_cast<std::uint64_t>(args.GetInt("min-poses", 1))) {
    std::cerr << "monitor: only " << track.poses << " poses received\n";
    return 1;
  }
  if (const auto bound = args.GetOptional("max-error-mm")) {
    const double p95_mm = track.error_m.Quantile(0.95) * 1000;
    if (!(p95_mm <= ParseDouble("--max-error-mm", *bound))) {
      std::cerr << "monitor: p95 position error " << p95_mm << " mm exceeds " << *bound << " mm\n";
      return 1;
    }
  }
  return 0;
}

}  // namespace

std::vector<CommandSpec> MonitorCommands() {
  std::vector<OptionSpec> options = {
      {"namespace", "NS", "the robot's namespace (default robot1)"},
      {"duration-s", "S", "stop after S seconds (default 600)"},
      {"idle-exit-s", "S", "stop when no pose came for S seconds (default 3)"},
      {"wait-first-s", "S", "give up when no pose came within S seconds (default 30)"},
      {"plot", "PREFIX", "write the trajectory figure to PREFIX.svg and PREFIX.png"},
      {"json", "FILE", "write the summary as JSON"},
      {"min-poses", "N", "exit 1 with fewer poses (default 1)"},
      {"max-error-mm", "E", "exit 1 when the p95 position error exceeds E mm"},
      {"quiet", "", "no line per second"}};
  for (auto& o : DdsOptions()) options.push_back(o);
  return {{"monitor", "follow a robot's poses: error against ground truth, rate, trajectory plot",
           "", false, options,
           "Subscribes rt/<ns>/zenith/pose, rt/<ns>/zenith/ground_truth (simulated cameras) and\n"
           "rt/zenith/landmark_map. Prints a line per second and a summary at the end.",
           RunMonitor}};
}

}  // namespace zenith::cli

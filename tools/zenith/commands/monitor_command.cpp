// zenith monitor: a client of a running system, like any other. Subscribes the robot's
// poses (and, from a simulated camera, the ground truth), prints pose, error and rate
// once a second, then an accuracy summary; draws the trajectory (SVG and PNG).
#include <cairo-svg.h>
#include <cairo.h>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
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

  // The figure as SVG and as PNG, painted once for both.
  std::string Svg(const std::string& title) const {
    std::string svg;
    cairo_surface_t* surface =
        cairo_svg_surface_create_for_stream(AppendToString, &svg, kWidth, kHeight);
    cairo_svg_surface_set_document_unit(surface, CAIRO_SVG_UNIT_PX);
    Finish(surface, title, "SVG");
    return svg;
  }
  std::string Png(const std::string& title) const {
    cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, kWidth, kHeight);
    const std::string png = Finish(surface, title, "PNG");
    return png;
  }

 private:
  static cairo_status_t AppendToString(void* closure, const unsigned char* data,
                                       unsigned int length) {
    static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
    return CAIRO_STATUS_SUCCESS;
  }

  // Paints on the surface and finishes it; an image surface's PNG bytes are returned.
  std::string Finish(cairo_surface_t* surface, const std::string& title, const char* format) const {
    cairo_t* cr = cairo_create(surface);
    Paint(cr, title);
    cairo_status_t status = cairo_status(cr);
    cairo_destroy(cr);
    std::string png;
    if (status == CAIRO_STATUS_SUCCESS &&
        cairo_surface_get_type(surface) == CAIRO_SURFACE_TYPE_IMAGE)
      status = cairo_surface_write_to_png_stream(surface, AppendToString, &png);
    cairo_surface_finish(surface);
    if (status == CAIRO_STATUS_SUCCESS) status = cairo_surface_status(surface);
    cairo_surface_destroy(surface);
    if (status != CAIRO_STATUS_SUCCESS)
      throw InputError(std::string("trajectory plot (") + format +
                       "): " + cairo_status_to_string(status));
    return png;
  }

  void Paint(cairo_t* cr, const std::string& title) const {
    const auto colour = [&](unsigned rgb) {
      cairo_set_source_rgb(cr, ((rgb >> 16) & 0xFF) / 255.0, ((rgb >> 8) & 0xFF) / 255.0,
                           (rgb & 0xFF) / 255.0);
    };
    // anchor: 0 left, 0.5 centre, 1 right of (u, v).
    const auto text = [&](double u, double v, double size, const std::string& t, double anchor) {
      cairo_set_font_size(cr, size);
      cairo_text_extents_t extents;
      cairo_text_extents(cr, t.c_str(), &extents);
      colour(0x000000);
      cairo_move_to(cr, u - anchor * extents.x_advance, v);
      cairo_show_text(cr, t.c_str());
    };
    const auto line = [&](double u0, double v0, double u1, double v1, unsigned rgb, double width) {
      colour(rgb);
      cairo_set_line_width(cr, width);
      cairo_move_to(cr, u0, v0);
      cairo_line_to(cr, u1, v1);
      cairo_stroke(cr);
    };
    const auto square = [&](double u, double v) {
      colour(0x1f77b4);
      cairo_rectangle(cr, u - 5, v - 5, 10, 10);
      cairo_fill(cr);
    };
    colour(0xffffff);
    cairo_paint(cr);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    text(kMargin, 24, 16, title, 0);
    for (double gx = std::ceil(x0_); gx <= x1_; gx += 1.0) {
      line(U(gx), V(y0_), U(gx), V(y1_), 0xe0e0e0, 1);
      text(U(gx), V(y0_) + 16, 11, FormatDouble(gx + 0.0), 0.5);  // + 0.0: no "-0"
    }
    for (double gy = std::ceil(y0_); gy <= y1_; gy += 1.0) {
      line(U(x0_), V(gy), U(x1_), V(gy), 0xe0e0e0, 1);
      text(U(x0_) - 6, V(gy) + 4, 11, FormatDouble(gy + 0.0), 1);
    }
    const auto path = [&](const std::vector<PlanarPose>& poses, unsigned rgb, double width) {
      if (poses.size() < 2) return;
      colour(rgb);
      cairo_set_line_width(cr, width);
      cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
      cairo_move_to(cr, U(poses.front().x), V(poses.front().y));
      for (const auto& p : poses) cairo_line_to(cr, U(p.x), V(p.y));
      cairo_stroke(cr);
    };
    path(track_.truth.points(), 0x222222, 3.0);
    path(track_.estimate.points(), 0xd62728, 1.2);
    for (const auto& l : track_.landmarks) {
      square(U(l.x_m), V(l.y_m));
      text(U(l.x_m) + 8, V(l.y_m) - 8, 11, std::to_string(l.id), 0);
    }
    const double lx = kWidth - kMargin - 170, ly = 20;
    line(lx, ly, lx + 30, ly, 0x222222, 3);
    text(lx + 36, ly + 4, 12, "ground truth", 0);
    line(lx, ly + 18, lx + 30, ly + 18, 0xd62728, 1.2);
    text(lx + 36, ly + 22, 12, "estimate", 0);
    square(lx + 15, ly + 36);
    text(lx + 36, ly + 40, 12, "landmarks", 0);
    text(kWidth / 2.0, kHeight - 8, 12, "x (m), map frame", 0.5);
  }

  static constexpr int kWidth = 900, kHeight = 700;
  static constexpr double kMargin = 50;
  double U(double x) const { return kMargin + (x - x0_) * scale_; }
  double V(double y) const { return kHeight - kMargin - (y - y0_) * scale_; }  // y up
  const Track& track_;
  double x0_ = 1e300, y0_ = 1e300, x1_ = -1e300, y1_ = -1e300, scale_ = 1;
};

PlanarPose FromMessage(const zenith_msgs_msg_dds__Pose_& m) { return {m.x, m.y, m.yaw}; }

// --web: a zenith::WebMonitorComponent in this process until SIGINT or SIGTERM.
int RunWebMonitor(const ParsedArgs& args) {
  runtime::LaunchFile launch;
  launch.source = "zenith monitor --web";
  launch.name = "monitor";
  launch.domain_id = DomainFromArgs(args);
  if (args.Has("dds-config")) launch.dds_config = args.Get("dds-config");
  // The container's own namespace (its lifecycle topics): a secured enclave may publish
  // only in its own, by default its last name (zenith security create-enclave).
  std::string container_ns = "monitor";
  if (const char* enclave = std::getenv("ROS_SECURITY_ENCLAVE"); enclave && *enclave) {
    const std::string e = enclave;
    container_ns = e.substr(e.find_last_of('/') + 1);
  }
  launch.ros_namespace = args.GetOr("container-namespace", container_ns);
  launch.libraries = {"zenith_components"};
  std::string parameters = "{bind_address: " + YamlQuoted(args.GetOr("bind", "127.0.0.1")) +
                           ", port: " + std::to_string(args.GetInt("port", 8080)) +
                           ", allow_commands: " + (args.Has("allow-commands") ? "true" : "false");
  if (args.Has("namespace")) parameters += ", namespaces: " + YamlQuoted(args.Get("namespace"));
  launch.components.push_back(
      {"zenith::WebMonitorComponent", "web_monitor", parameters + "}", "active"});
  return HostComponents(launch, "zenith monitor", args.GetDouble("duration-s", 1e9));
}

int RunMonitor(const ParsedArgs& args) {
  if (args.Has("web")) return RunWebMonitor(args);
  const std::string ns = args.GetOr("namespace", "robot1");
  const double duration_s = args.GetDouble("duration-s", 600);
  const double idle_s = args.GetDouble("idle-exit-s", 3);
  const double wait_first_s = args.GetDouble("wait-first-s", 30);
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
    WriteFileAtomic(*prefix + ".png", plot.Png(title.str()));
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
      {"duration-s", "S", "stop after S seconds (default 600; --web: until stopped)", false, 0.001,
       std::numeric_limits<double>::infinity()},
      {"idle-exit-s", "S", "stop when no pose came for S seconds (default 3)", false, 0.001,
       std::numeric_limits<double>::infinity()},
      {"wait-first-s", "S", "give up when no pose came within S seconds (default 30)", false, 0.001,
       std::numeric_limits<double>::infinity()},
      {"plot", "PREFIX", "write the trajectory figure to PREFIX.svg and PREFIX.png"},
      {"json", "FILE", "write the summary as JSON"},
      {"min-poses", "N", "exit 1 with fewer poses (default 1)"},
      {"max-error-mm", "E", "exit 1 when the p95 position error exceeds E mm"},
      {"quiet", "", "no line per second"},
      {"web", "", "serve the fleet as a live web page instead (every robot, unless --namespace)"},
      {"bind", "ADDR", "--web: address to listen on (default 127.0.0.1, this host only)"},
      {"port", "N", "--web: TCP port (default 8080; 0: any free port)", false, 0, 65535},
      {"allow-commands", "", "--web: lifecycle buttons on the page"},
      {"container-namespace", "NS",
       "--web: the monitor's own namespace (default: the security enclave's last name, or "
       "monitor)"}};
  for (auto& o : DdsOptions()) options.push_back(o);
  return {{"monitor", "follow a robot's poses: error against ground truth, rate, trajectory plot",
           "", false, options,
           "Subscribes rt/<ns>/zenith/pose, rt/<ns>/zenith/ground_truth (simulated cameras) and\n"
           "rt/zenith/landmark_map. Prints a line per second and a summary at the end.\n"
           "With --web, serves http://ADDR:PORT/ instead: the map, every robot's pose,\n"
           "trail, covariance and error, the selected robot's debug overlay and the\n"
           "components' states (zenith::WebMonitorComponent), until SIGINT or SIGTERM.",
           RunMonitor}};
}

}  // namespace zenith::cli

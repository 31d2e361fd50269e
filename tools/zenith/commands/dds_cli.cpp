#include "dds_cli.hpp"

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <iostream>
#include <thread>

#include "json.hpp"

namespace zenith::cli {

namespace {

std::atomic<bool> g_stop_signal{false};
extern "C" void OnStopSignal(int) { g_stop_signal = true; }

using json::Value;

template <typename T, typename F>
Value Array(const T* items, std::uint32_t n, F&& each) {
  Value out = Value::array();
  for (std::uint32_t i = 0; i < n; ++i) out.push_back(each(items[i]));
  return out;
}

Value Numbers(const double* v, std::uint32_t n) { return Value(std::vector<double>(v, v + n)); }

Value Header(const std_msgs_msg_dds__Header_& h) {
  return {{"stamp", {{"sec", h.stamp.sec}, {"nanosec", h.stamp.nanosec}}},
          {"frame_id", json::String(h.frame_id)}};
}

Value Ids(const dds_sequence_uint16& s) {
  return Value(std::vector<std::uint16_t>(s._buffer, s._buffer + s._length));
}

Value Xyz(double x, double y, double z) { return {{"x", x}, {"y", y}, {"z", z}}; }
Value Xyzw(double x, double y, double z, double w) {
  return {{"x", x}, {"y", y}, {"z", z}, {"w", w}};
}

Value GeometryPose(const geometry_msgs_msg_dds__Pose_& p) {
  return {
      {"position", Xyz(p.position.x, p.position.y, p.position.z)},
      {"orientation", Xyzw(p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w)}};
}

}  // namespace

std::vector<OptionSpec> DdsOptions() {
  return {{"domain", "ID", "DDS domain (default $ZENITH_DOMAIN_ID, else 0)", false, 0, 229},
          {"dds-config", "FILE", "Cyclone DDS XML (default $CYCLONEDDS_URI, else Cyclone's)"}};
}

int DomainFromArgs(const ParsedArgs& args) {
  const char* env = std::getenv("ZENITH_DOMAIN_ID");
  const long long domain = args.Has("domain") ? ParseInt("--domain", args.Get("domain"))
                           : env              ? ParseInt("$ZENITH_DOMAIN_ID", env)
                                              : 0;
  if (domain < 0 || domain > 229) throw UsageError("--domain: expected 0 to 229");
  return static_cast<int>(domain);
}

std::unique_ptr<dds::Participant> ParticipantFromArgs(const ParsedArgs& args) {
  const int domain = DomainFromArgs(args);
  const std::string config = args.Has("dds-config") ? "file://" + args.Get("dds-config") : "";
  return std::make_unique<dds::Participant>(static_cast<dds_domainid_t>(domain), config);
}

std::string DdsTopicName(const std::string& name) {
  if (name.rfind("rt/", 0) == 0) return name;
  std::string n = name;
  while (!n.empty() && n.front() == '/') n.erase(n.begin());
  return "rt/" + n;
}

std::string ToJson(const zenith_msgs_msg_dds__Pose_& m) {
  return json::Line(Value({{"header", Header(m.header)},
                           {"child_frame_id", json::String(m.child_frame_id)},
                           {"x", m.x},
                           {"y", m.y},
                           {"yaw", m.yaw},
                           {"roll", m.roll},
                           {"pitch", m.pitch},
                           {"tilt_estimated", m.tilt_estimated},
                           {"covariance", Numbers(m.covariance, 9)},
                           {"landmarks_used", Ids(m.landmarks_used)},
                           {"landmarks_rejected", Ids(m.landmarks_rejected)},
                           {"rms_px", m.rms_px},
                           {"map_version", m.map_version}}));
}

std::string ToJson(const zenith_msgs_msg_dds__LandmarkMap_& m) {
  const auto types = Array(m.landmark_types._buffer, m.landmark_types._length, [](const auto& t) {
    return Value({{"name", json::String(t.name)},
                  {"pitch_m", t.pitch_m},
                  {"dot_diameter_m", t.dot_diameter_m},
                  {"mirrored", t.mirrored}});
  });
  const auto landmarks = Array(m.landmarks._buffer, m.landmarks._length, [](const auto& l) {
    return Value({{"id", l.id},
                  {"type", json::String(l.type)},
                  {"x", l.x},
                  {"y", l.y},
                  {"z", l.z},
                  {"yaw", l.yaw},
                  {"roll", l.roll},
                  {"pitch", l.pitch},
                  {"std_xy_m", l.std_xy_m},
                  {"std_yaw_rad", l.std_yaw_rad},
                  {"observations", l.observations}});
  });
  return json::Line(Value({{"header", Header(m.header)},
                           {"map_id", json::String(m.map_id)},
                           {"version", m.version},
                           {"replace", m.replace},
                           {"reference_id", m.reference_id},
                           {"landmark_types", types},
                           {"landmarks", landmarks}}));
}

std::string ToJson(const zenith_msgs_msg_dds__LandmarkObservations_& m) {
  const auto landmarks = Array(m.landmarks._buffer, m.landmarks._length, [](const auto& o) {
    const auto dots = Array(o.dots._buffer, o.dots._length, [](const auto& d) {
      return Value({{"cell", d.cell}, {"u", d.u}, {"v", d.v}});
    });
    return Value({{"id", o.id},
                  {"type", json::String(o.type)},
                  {"center_u", o.center_u},
                  {"center_v", o.center_v},
                  {"yaw_image", o.yaw_image},
                  {"pitch_px", o.pitch_px},
                  {"dots", dots}});
  });
  return json::Line(Value({{"header", Header(m.header)},
                           {"frame_sequence", m.frame_sequence},
                           {"landmarks", landmarks}}));
}

std::string ToJson(const zenith_msgs_msg_dds__Image_& m) {
  return json::Line(Value({{"header", Header(m.header)},
                           {"sequence_number", m.sequence_number},
                           {"device_time_ns", m.device_time_ns},
                           {"width", m.width},
                           {"height", m.height},
                           {"bits_per_pixel", m.bits_per_pixel},
                           {"data_bytes", m.data._length}}));
}

std::string ToJson(const zenith_msgs_msg_dds__CalibrationRequest_& m) {
  return json::Line(Value({{"header", Header(m.header)},
                           {"request_id", m.request_id},
                           {"command", json::String(m.command)},
                           {"pattern", json::String(m.pattern)},
                           {"rows", m.rows},
                           {"cols", m.cols},
                           {"square_m", m.square_m},
                           {"views", m.views},
                           {"fix_aspect", m.fix_aspect},
                           {"k3", m.k3}}));
}

std::string ToJson(const zenith_msgs_msg_dds__CalibrationResult_& m) {
  return json::Line(Value({{"header", Header(m.header)},
                           {"request_id", m.request_id},
                           {"ok", m.ok},
                           {"error", json::String(m.error)},
                           {"views_used", m.views_used},
                           {"rms_px", m.rms_px},
                           {"width", m.width},
                           {"height", m.height},
                           {"k", Numbers(m.k, 9)},
                           {"d", Numbers(m.d._buffer, m.d._length)},
                           {"distortion_model", json::String(m.distortion_model)},
                           {"calibration_file", json::String(m.calibration_file)}}));
}

std::string ToJson(const zenith_msgs_msg_dds__LifecycleCommand_& m) {
  return json::Line(Value({{"header", Header(m.header)},
                           {"request_id", m.request_id},
                           {"component_name", json::String(m.component_name)},
                           {"transition", json::String(m.transition)}}));
}

std::string ToJson(const zenith_msgs_msg_dds__ComponentState_& m) {
  return json::Line(Value({{"header", Header(m.header)},
                           {"component_name", json::String(m.component_name)},
                           {"state", json::String(m.state)},
                           {"request_id", m.request_id},
                           {"result", json::String(m.result)},
                           {"message", json::String(m.message)}}));
}

std::string ToJson(const diagnostic_msgs_msg_dds__DiagnosticArray_& m) {
  const auto status = Array(m.status._buffer, m.status._length, [](const auto& s) {
    // The values as one object, key -> value (a report's keys are unique).
    Value values = Value::object();
    for (std::uint32_t i = 0; i < s.values._length; ++i)
      values[std::string(s.values._buffer[i].key ? s.values._buffer[i].key : "")] =
          json::String(s.values._buffer[i].value);
    return Value({{"level", s.level},
                  {"name", json::String(s.name)},
                  {"message", json::String(s.message)},
                  {"hardware_id", json::String(s.hardware_id)},
                  {"values", values}});
  });
  return json::Line(Value({{"header", Header(m.header)}, {"status", status}}));
}

std::string ToJson(const geometry_msgs_msg_dds__PoseWithCovarianceStamped_& m) {
  const Value pose =
      Value({{"pose", GeometryPose(m.pose.pose)}, {"covariance", Numbers(m.pose.covariance, 36)}});
  return json::Line(Value({{"header", Header(m.header)}, {"pose", pose}}));
}

std::string ToJson(const tf2_msgs_msg_dds__TFMessage_& m) {
  const auto transforms = Array(m.transforms._buffer, m.transforms._length, [](const auto& t) {
    const auto& tr = t.transform;
    const Value translation =
        Value({{"x", tr.translation.x}, {"y", tr.translation.y}, {"z", tr.translation.z}});
    const Value rotation = Value(
        {{"x", tr.rotation.x}, {"y", tr.rotation.y}, {"z", tr.rotation.z}, {"w", tr.rotation.w}});
    return Value({{"header", Header(t.header)},
                  {"child_frame_id", json::String(t.child_frame_id)},
                  {"transform", Value({{"translation", translation}, {"rotation", rotation}})}});
  });
  return json::Line(Value({{"transforms", transforms}}));
}

std::string ToJson(const sensor_msgs_msg_dds__Image_& m) {
  return json::Line(Value({{"header", Header(m.header)},
                           {"height", m.height},
                           {"width", m.width},
                           {"encoding", json::String(m.encoding)},
                           {"is_bigendian", m.is_bigendian},
                           {"step", m.step},
                           {"data_bytes", m.data._length}}));
}

std::string ToJson(const sensor_msgs_msg_dds__CompressedImage_& m) {
  return json::Line(Value({{"header", Header(m.header)},
                           {"format", json::String(m.format)},
                           {"data_bytes", m.data._length}}));
}

std::string ToJson(const sensor_msgs_msg_dds__CameraInfo_& m) {
  return json::Line(Value({{"header", Header(m.header)},
                           {"height", m.height},
                           {"width", m.width},
                           {"distortion_model", json::String(m.distortion_model)},
                           {"d", Numbers(m.d._buffer, m.d._length)},
                           {"k", Numbers(m.k, 9)},
                           {"r", Numbers(m.r, 9)},
                           {"p", Numbers(m.p, 12)},
                           {"binning_x", m.binning_x},
                           {"binning_y", m.binning_y}}));
}

std::string YamlQuoted(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

int HostComponents(const runtime::LaunchFile& launch, const std::string& command, double duration_s,
                   const std::function<void(runtime::Container&)>& on_status,
                   const std::function<void(runtime::Container&)>& on_stopped) {
  runtime::Container container(launch, runtime::ComponentLibraryDirs());
  container.Load();
  const auto failures = container.Start();
  if (!failures.empty()) {
    for (const auto& f : failures) std::cerr << command << ": " << f << "\n";
    return 1;
  }
  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  using Clock = std::chrono::steady_clock;
  const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(std::min(duration_s, 1e9)));
  std::atomic<bool> stop{false};
  std::thread watch([&] {
    while (!stop) {
      if (g_stop_signal || Clock::now() >= end) stop = true;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  container.Spin(stop, std::chrono::milliseconds(2000), [&] {
    if (on_status) on_status(container);
  });
  stop = true;
  watch.join();
  container.Stop();
  if (on_stopped) on_stopped(container);
  return container.faulted() ? 3 : 0;
}

}  // namespace zenith::cli

#include "dds_cli.hpp"

#include <cstdlib>
#include <sstream>

#include "json.hpp"

namespace zenith::cli {

namespace {

// A small JSON object writer: fields in order, nested objects and arrays by text.
class Object {
 public:
  Object& Field(const char* name, const std::string& json_value) {
    text_ += (text_.size() > 1 ? ", " : "") + json::Quote(name) + ": " + json_value;
    return *this;
  }
  Object& Num(const char* name, double v) { return Field(name, json::Number(v)); }
  Object& Int(const char* name, long long v) { return Field(name, std::to_string(v)); }
  Object& UInt(const char* name, unsigned long long v) { return Field(name, std::to_string(v)); }
  Object& Bool(const char* name, bool v) { return Field(name, v ? "true" : "false"); }
  Object& Str(const char* name, const char* s) { return Field(name, json::Quote(s ? s : "")); }
  std::string Done() const { return text_ + "}"; }

 private:
  std::string text_ = "{";
};

template <typename T, typename F>
std::string Array(const T* items, std::uint32_t n, F&& each) {
  std::string out = "[";
  for (std::uint32_t i = 0; i < n; ++i) out += (i ? ", " : "") + each(items[i]);
  return out + "]";
}

std::string Numbers(const double* v, std::uint32_t n) {
  return Array(v, n, [](double x) { return json::Number(x); });
}

std::string Header(const std_msgs_msg_dds__Header_& h) {
  const std::string stamp = Object().Int("sec", h.stamp.sec).Int("nanosec", h.stamp.nanosec).Done();
  return Object().Field("stamp", stamp).Str("frame_id", h.frame_id).Done();
}

std::string Ids(const dds_sequence_uint16& s) {
  return Array(s._buffer, s._length, [](std::uint16_t id) { return std::to_string(id); });
}

std::string GeometryPose(const geometry_msgs_msg_dds__Pose_& p) {
  const std::string position =
      Object().Num("x", p.position.x).Num("y", p.position.y).Num("z", p.position.z).Done();
  const std::string orientation = Object()
                                      .Num("x", p.orientation.x)
                                      .Num("y", p.orientation.y)
                                      .Num("z", p.orientation.z)
                                      .Num("w", p.orientation.w)
                                      .Done();
  return Object().Field("position", position).Field("orientation", orientation).Done();
}

}  // namespace

std::vector<OptionSpec> DdsOptions() {
  return {{"domain", "ID", "DDS domain (default $ZENITH_DOMAIN_ID, else 0)"},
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
  return Object()
      .Field("header", Header(m.header))
      .Str("child_frame_id", m.child_frame_id)
      .Num("x", m.x)
      .Num("y", m.y)
      .Num("yaw", m.yaw)
      .Num("roll", m.roll)
      .Num("pitch", m.pitch)
      .Bool("tilt_estimated", m.tilt_estimated)
      .Field("covariance", Numbers(m.covariance, 9))
      .Field("landmarks_used", Ids(m.landmarks_used))
      .Field("landmarks_rejected", Ids(m.landmarks_rejected))
      .Num("rms_px", m.rms_px)
      .Int("map_version", m.map_version)
      .Done();
}

std::string ToJson(const zenith_msgs_msg_dds__LandmarkMap_& m) {
  const auto types = Array(m.landmark_types._buffer, m.landmark_types._length, [](const auto& t) {
    return Object()
        .Str("name", t.name)
        .Num("pitch_m", t.pitch_m)
        .Num("dot_diameter_m", t.dot_diameter_m)
        .Bool("mirrored", t.mirrored)
        .Done();
  });
  const auto landmarks = Array(m.landmarks._buffer, m.landmarks._length, [](const auto& l) {
    return Object()
        .Int("id", l.id)
        .Str("type", l.type)
        .Num("x", l.x)
        .Num("y", l.y)
        .Num("z", l.z)
        .Num("yaw", l.yaw)
        .Num("roll", l.roll)
        .Num("pitch", l.pitch)
        .Num("std_xy_m", l.std_xy_m)
        .Num("std_yaw_rad", l.std_yaw_rad)
        .Int("observations", l.observations)
        .Done();
  });
  return Object()
      .Field("header", Header(m.header))
      .Str("map_id", m.map_id)
      .Int("version", m.version)
      .Bool("replace", m.replace)
      .Int("reference_id", m.reference_id)
      .Field("landmark_types", types)
      .Field("landmarks", landmarks)
      .Done();
}

std::string ToJson(const zenith_msgs_msg_dds__LandmarkObservations_& m) {
  const auto landmarks = Array(m.landmarks._buffer, m.landmarks._length, [](const auto& o) {
    const auto dots = Array(o.dots._buffer, o.dots._length, [](const auto& d) {
      return Object().Int("cell", d.cell).Num("u", d.u).Num("v", d.v).Done();
    });
    return Object()
        .Int("id", o.id)
        .Str("type", o.type)
        .Num("center_u", o.center_u)
        .Num("center_v", o.center_v)
        .Num("yaw_image", o.yaw_image)
        .Num("pitch_px", o.pitch_px)
        .Field("dots", dots)
        .Done();
  });
  return Object()
      .Field("header", Header(m.header))
      .UInt("frame_sequence", m.frame_sequence)
      .Field("landmarks", landmarks)
      .Done();
}

std::string ToJson(const zenith_msgs_msg_dds__Image_& m) {
  return Object()
      .Field("header", Header(m.header))
      .UInt("sequence_number", m.sequence_number)
      .Int("device_time_ns", m.device_time_ns)
      .Int("width", m.width)
      .Int("height", m.height)
      .Int("bits_per_pixel", m.bits_per_pixel)
      .Int("data_bytes", m.data._length)
      .Done();
}

std::string ToJson(const zenith_msgs_msg_dds__CalibrationRequest_& m) {
  return Object()
      .Field("header", Header(m.header))
      .UInt("request_id", m.request_id)
      .Str("command", m.command)
      .Str("pattern", m.pattern)
      .Int("rows", m.rows)
      .Int("cols", m.cols)
      .Num("square_m", m.square_m)
      .Int("views", m.views)
      .Bool("fix_aspect", m.fix_aspect)
      .Bool("k3", m.k3)
      .Done();
}

std::string ToJson(const zenith_msgs_msg_dds__CalibrationResult_& m) {
  return Object()
      .Field("header", Header(m.header))
      .UInt("request_id", m.request_id)
      .Bool("ok", m.ok)
      .Str("error", m.error)
      .Int("views_used", m.views_used)
      .Num("rms_px", m.rms_px)
      .Int("width", m.width)
      .Int("height", m.height)
      .Field("k", Numbers(m.k, 9))
      .Field("d", Numbers(m.d._buffer, m.d._length))
      .Str("distortion_model", m.distortion_model)
      .Str("calibration_file", m.calibration_file)
      .Done();
}

std::string ToJson(const zenith_msgs_msg_dds__LifecycleCommand_& m) {
  return Object()
      .Field("header", Header(m.header))
      .UInt("request_id", m.request_id)
      .Str("component_name", m.component_name)
      .Str("transition", m.transition)
      .Done();
}

std::string ToJson(const zenith_msgs_msg_dds__ComponentState_& m) {
  return Object()
      .Field("header", Header(m.header))
      .Str("component_name", m.component_name)
      .Str("state", m.state)
      .UInt("request_id", m.request_id)
      .Str("result", m.result)
      .Str("message", m.message)
      .Done();
}

std::string ToJson(const geometry_msgs_msg_dds__PoseWithCovarianceStamped_& m) {
  const std::string pose = Object()
                               .Field("pose", GeometryPose(m.pose.pose))
                               .Field("covariance", Numbers(m.pose.covariance, 36))
                               .Done();
  return Object().Field("header", Header(m.header)).Field("pose", pose).Done();
}

std::string ToJson(const tf2_msgs_msg_dds__TFMessage_& m) {
  const auto transforms = Array(m.transforms._buffer, m.transforms._length, [](const auto& t) {
    const auto& tr = t.transform;
    const std::string translation = Object()
                                        .Num("x", tr.translation.x)
                                        .Num("y", tr.translation.y)
                                        .Num("z", tr.translation.z)
                                        .Done();
    const std::string rotation = Object()
                                     .Num("x", tr.rotation.x)
                                     .Num("y", tr.rotation.y)
                                     .Num("z", tr.rotation.z)
                                     .Num("w", tr.rotation.w)
                                     .Done();
    return Object()
        .Field("header", Header(t.header))
        .Str("child_frame_id", t.child_frame_id)
        .Field("transform",
               Object().Field("translation", translation).Field("rotation", rotation).Done())
        .Done();
  });
  return Object().Field("transforms", transforms).Done();
}

std::string ToJson(const sensor_msgs_msg_dds__Image_& m) {
  return Object()
      .Field("header", Header(m.header))
      .Int("height", m.height)
      .Int("width", m.width)
      .Str("encoding", m.encoding)
      .Int("is_bigendian", m.is_bigendian)
      .Int("step", m.step)
      .Int("data_bytes", m.data._length)
      .Done();
}

std::string ToJson(const sensor_msgs_msg_dds__CameraInfo_& m) {
  return Object()
      .Field("header", Header(m.header))
      .Int("height", m.height)
      .Int("width", m.width)
      .Str("distortion_model", m.distortion_model)
      .Field("d", Numbers(m.d._buffer, m.d._length))
      .Field("k", Numbers(m.k, 9))
      .Field("r", Numbers(m.r, 9))
      .Field("p", Numbers(m.p, 12))
      .Int("binning_x", m.binning_x)
      .Int("binning_y", m.binning_y)
      .Done();
}

}  // namespace zenith::cli

#include "zenith/messages/messages.hpp"

#include <chrono>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "zenith/geometry/pose.hpp"
#include "zenith/io/error.hpp"
#include "zenith/landmark/codec.hpp"

namespace zenith::messages {

namespace {

char* Chars(const std::string& s) { return const_cast<char*>(s.c_str()); }

template <typename Seq, typename T>
void PointSequence(Seq* seq, std::vector<T>& storage) {
  seq->_maximum = seq->_length = static_cast<std::uint32_t>(storage.size());
  seq->_buffer = storage.empty() ? nullptr : storage.data();
  seq->_release = false;
}

void CheckFinite(double value, const std::string& what) {
  if (!std::isfinite(value)) throw InputError(what + " is not a finite number");
}

std::vector<std::uint16_t> Ids(const std::vector<int>& ids) {
  return std::vector<std::uint16_t>(ids.begin(), ids.end());
}

void FillPose(const Eigen::Isometry3d& T, geometry_msgs_msg_dds__Point_* p,
              geometry_msgs_msg_dds__Quaternion_* q) {
  p->x = T.translation().x();
  p->y = T.translation().y();
  p->z = T.translation().z();
  const Eigen::Quaterniond r(T.rotation());
  q->x = r.x(), q->y = r.y(), q->z = r.z(), q->w = r.w();
}

}  // namespace

builtin_interfaces_msg_dds__Time_ ToStamp(std::int64_t time_ns) {
  builtin_interfaces_msg_dds__Time_ t{};
  std::int64_t sec = time_ns / 1000000000;
  std::int64_t nsec = time_ns % 1000000000;
  if (nsec < 0) nsec += 1000000000, --sec;
  t.sec = static_cast<std::int32_t>(sec);
  t.nanosec = static_cast<std::uint32_t>(nsec);
  return t;
}

std::int64_t FromStamp(const builtin_interfaces_msg_dds__Time_& stamp) {
  return static_cast<std::int64_t>(stamp.sec) * 1000000000 + stamp.nanosec;
}

std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// --- LandmarkMap ----------------------------------------------------------------------

MapMessage::MapMessage(const LandmarkMap& map, const std::string& map_id, std::uint32_t version,
                       std::int64_t time_ns, bool replace)
    : map_(map), map_id_(map_id) {
  msg_.header.stamp = ToStamp(time_ns);
  msg_.header.frame_id = Chars(map_.frame_id);
  msg_.map_id = Chars(map_id_);
  msg_.version = version;
  msg_.replace = replace;
  msg_.reference_id = map_.reference_id.value_or(0);
  for (const auto& [name, type] : map_.landmark_types) type_names_.push_back(name);
  std::size_t i = 0;
  for (const auto& [name, type] : map_.landmark_types) {
    zenith_msgs_msg_dds__LandmarkType_ t{};
    t.name = Chars(type_names_[i++]);
    t.pitch_m = type.pitch_m;
    t.dot_diameter_m = type.dot_diameter_m;
    t.mirrored = type.mirrored;
    types_.push_back(t);
  }
  for (const auto& l : map_.landmarks) {
    zenith_msgs_msg_dds__Landmark_ m{};
    m.id = static_cast<std::uint16_t>(l.id);
    m.type = Chars(l.type);
    m.x = l.x_m, m.y = l.y_m, m.z = l.z_m;
    m.yaw = l.yaw_rad, m.roll = l.roll_rad, m.pitch = l.pitch_rad;
    m.std_xy_m = l.std_xy_m.value_or(-1.0);
    m.std_yaw_rad = l.std_yaw_rad.value_or(-1.0);
    m.observations = l.observations.value_or(-1);
    landmarks_.push_back(m);
  }
  PointSequence(&msg_.landmark_types, types_);
  PointSequence(&msg_.landmarks, landmarks_);
}

LandmarkMap ParseMap(const zenith_msgs_msg_dds__LandmarkMap_& msg) {
  LandmarkMap map;
  map.frame_id = Text(msg.header.frame_id);
  if (map.frame_id.empty()) throw InputError("landmark map sample: empty frame_id");
  if (msg.reference_id != 0) map.reference_id = msg.reference_id;
  map.landmark_types.clear();
  for (std::uint32_t i = 0; i < msg.landmark_types._length; ++i) {
    const auto& t = msg.landmark_types._buffer[i];
    LandmarkType type;
    type.pitch_m = t.pitch_m;
    type.dot_diameter_m = t.dot_diameter_m;
    type.mirrored = t.mirrored;
    map.landmark_types[Text(t.name)] = type;
  }
  for (std::uint32_t i = 0; i < msg.landmarks._length; ++i) {
    const auto& m = msg.landmarks._buffer[i];
    MapLandmark l;
    l.id = m.id;
    l.type = Text(m.type);
    l.x_m = m.x, l.y_m = m.y, l.z_m = m.z;
    l.yaw_rad = m.yaw, l.roll_rad = m.roll, l.pitch_rad = m.pitch;
    // Unknown on the wire: a negative standard deviation, observations -1. NaN, infinities
    // and other negative counts are kept, for the map's validation to refuse.
    if (!(m.std_xy_m < 0)) l.std_xy_m = m.std_xy_m;
    if (!(m.std_yaw_rad < 0)) l.std_yaw_rad = m.std_yaw_rad;
    if (m.observations != -1) l.observations = m.observations;
    map.landmarks.push_back(l);
  }
  std::string why;
  if (!map.IsValid(&why))
    throw InputError("landmark map sample (version " + std::to_string(msg.version) + "): " + why);
  return map;
}

// --- Pose -----------------------------------------------------------------------------

localize::RobotPose ParsePose(const zenith_msgs_msg_dds__Pose_& msg,
                              const Eigen::Isometry3d& T_base_camera) {
  for (const double v : {msg.x, msg.y, msg.yaw, msg.roll, msg.pitch}) CheckFinite(v, "pose sample");
  localize::RobotPose pose;
  pose.time_ns = FromStamp(msg.header.stamp);
  pose.x_m = msg.x, pose.y_m = msg.y, pose.yaw_rad = msg.yaw;
  pose.roll_rad = msg.roll, pose.pitch_rad = msg.pitch;
  pose.tilt_estimated = msg.tilt_estimated;
  pose.T_world_base = MakeTransform(msg.x, msg.y, 0.0, msg.roll, msg.pitch, msg.yaw);
  pose.T_world_camera = pose.T_world_base * T_base_camera;
  for (std::uint32_t i = 0; i < msg.landmarks_used._length; ++i)
    pose.landmarks_used.push_back(msg.landmarks_used._buffer[i]);
  pose.rms_px = msg.rms_px;
  return pose;
}

PoseMessage::PoseMessage(const localize::RobotPose& pose, const PoseFrames& frames,
                         std::uint32_t map_version)
    : frames_(frames), used_(Ids(pose.landmarks_used)), rejected_(Ids(pose.landmarks_rejected)) {
  msg_.header.stamp = ToStamp(pose.time_ns);
  msg_.header.frame_id = Chars(frames_.map_frame);
  msg_.child_frame_id = Chars(frames_.base_frame);
  msg_.x = pose.x_m, msg_.y = pose.y_m, msg_.yaw = pose.yaw_rad;
  msg_.roll = pose.roll_rad, msg_.pitch = pose.pitch_rad;
  msg_.tilt_estimated = pose.tilt_estimated;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) msg_.covariance[3 * r + c] = pose.covariance(r, c);
  PointSequence(&msg_.landmarks_used, used_);
  PointSequence(&msg_.landmarks_rejected, rejected_);
  msg_.rms_px = pose.rms_px;
  msg_.map_version = map_version;
}

RosPoseMessage::RosPoseMessage(const localize::RobotPose& pose, const PoseFrames& frames)
    : frames_(frames) {
  msg_.header.stamp = ToStamp(pose.time_ns);
  msg_.header.frame_id = Chars(frames_.map_frame);
  FillPose(pose.T_world_base, &msg_.pose.pose.position, &msg_.pose.pose.orientation);
  // Row-major 6x6 over x, y, z, rotation about x, y, z.
  constexpr double kNotEstimated = 1e6;
  const int index[3] = {0, 1, 5};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      msg_.pose.covariance[6 * index[r] + index[c]] = pose.covariance(r, c);
  for (const int i : {2, 3, 4}) msg_.pose.covariance[6 * i + i] = kNotEstimated;
}

TfMessage::TfMessage(const localize::RobotPose& pose, const PoseFrames& frames)
    : TfMessage(pose.T_world_base, pose.time_ns, frames.map_frame, frames.base_frame) {}

TfMessage::TfMessage(const Eigen::Isometry3d& T, std::int64_t time_ns,
                     const std::string& parent_frame, const std::string& child_frame)
    : parent_frame_(parent_frame), child_frame_(child_frame) {
  transform_.header.stamp = ToStamp(time_ns);
  transform_.header.frame_id = Chars(parent_frame_);
  transform_.child_frame_id = Chars(child_frame_);
  transform_.transform.translation.x = T.translation().x();
  transform_.transform.translation.y = T.translation().y();
  transform_.transform.translation.z = T.translation().z();
  const Eigen::Quaterniond r(T.rotation());
  auto& q = transform_.transform.rotation;
  q.x = r.x(), q.y = r.y(), q.z = r.z(), q.w = r.w();
  msg_.transforms._maximum = msg_.transforms._length = 1;
  msg_.transforms._buffer = &transform_;
  msg_.transforms._release = false;
}

std::optional<Eigen::Isometry3d> ParseTransform(const tf2_msgs_msg_dds__TFMessage_& msg,
                                                const std::string& parent_frame,
                                                const std::string& child_frame,
                                                const std::string& source) {
  for (std::uint32_t i = 0; i < msg.transforms._length; ++i) {
    const auto& t = msg.transforms._buffer[i];
    // Strings from the wire may be null in a malformed sample.
    if (!t.header.frame_id || !t.child_frame_id || parent_frame != t.header.frame_id ||
        child_frame != t.child_frame_id)
      continue;
    const auto& v = t.transform.translation;
    const auto& q = t.transform.rotation;
    const double values[] = {v.x, v.y, v.z, q.x, q.y, q.z, q.w};
    for (double value : values)
      if (!std::isfinite(value))
        throw InputError(source + ": transform " + parent_frame + " -> " + child_frame +
                         " holds a value that is not finite");
    const Eigen::Quaterniond rotation(q.w, q.x, q.y, q.z);
    if (std::abs(rotation.norm() - 1.0) > 1e-3)
      throw InputError(source + ": transform " + parent_frame + " -> " + child_frame +
                       ": rotation quaternion of length " + std::to_string(rotation.norm()) +
                       " (expected 1)");
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = rotation.normalized().toRotationMatrix();
    T.translation() = Eigen::Vector3d(v.x, v.y, v.z);
    return T;
  }
  return std::nullopt;
}

// --- LandmarkObservations ---------------------------------------------------------------

ObservationsMessage::ObservationsMessage(const std::vector<detect::Detection>& detections,
                                         std::int64_t time_ns, std::uint64_t frame_sequence,
                                         const std::string& camera_frame)
    : detections_(detections), camera_frame_(camera_frame) {
  msg_.header.stamp = ToStamp(time_ns);
  msg_.header.frame_id = Chars(camera_frame_);
  msg_.frame_sequence = frame_sequence;
  dots_.resize(detections_.size());
  for (std::size_t i = 0; i < detections_.size(); ++i) {
    const auto& d = detections_[i];
    for (const auto& dot : d.dots)
      dots_[i].push_back(
          {static_cast<std::uint8_t>(dot.cell), dot.center_px.x(), dot.center_px.y()});
    zenith_msgs_msg_dds__LandmarkObservation_ o{};
    o.id = static_cast<std::uint16_t>(d.id);
    o.type = Chars(d.type);
    o.center_u = d.center_px.x(), o.center_v = d.center_px.y();
    o.yaw_image = d.yaw_image_rad;
    o.pitch_px = d.pitch_px;
    PointSequence(&o.dots, dots_[i]);
    landmarks_.push_back(o);
  }
  PointSequence(&msg_.landmarks, landmarks_);
}

map::FrameObservation ParseObservations(const zenith_msgs_msg_dds__LandmarkObservations_& msg) {
  map::FrameObservation frame;
  frame.time_ns = FromStamp(msg.header.stamp);
  frame.source = "frame " + std::to_string(msg.frame_sequence);
  // Checked before anything is read: one frame of a ceiling camera sees tens of landmarks.
  if (msg.landmarks._length > kMaxObservationsPerFrame)
    throw InputError("observations of frame " + std::to_string(msg.frame_sequence) + ": " +
                     std::to_string(msg.landmarks._length) + " landmarks, more than the " +
                     std::to_string(kMaxObservationsPerFrame) + " a frame may hold");
  for (std::uint32_t i = 0; i < msg.landmarks._length; ++i) {
    const auto& o = msg.landmarks._buffer[i];
    const std::string what = "observation of landmark " + std::to_string(o.id);
    if (!IsValidId(o.id)) throw InputError(what + ": not a valid landmark ID");
    detect::Detection d;
    d.id = o.id;
    d.type = Text(o.type);
    if (d.type.empty()) throw InputError(what + ": empty landmark type");
    CheckFinite(o.center_u, what + ": center_u");
    CheckFinite(o.center_v, what + ": center_v");
    CheckFinite(o.yaw_image, what + ": yaw_image");
    CheckFinite(o.pitch_px, what + ": pitch_px");
    d.center_px = {o.center_u, o.center_v};
    d.yaw_image_rad = o.yaw_image;
    d.pitch_px = o.pitch_px;
    if (o.dots._length < 3 || o.dots._length > 16)
      throw InputError(what + ": expected 3 to 16 dots, got " + std::to_string(o.dots._length));
    for (std::uint32_t k = 0; k < o.dots._length; ++k) {
      const auto& dot = o.dots._buffer[k];
      if (dot.cell > 15) throw InputError(what + ": cell " + std::to_string(dot.cell) + " > 15");
      CheckFinite(dot.u, what + ": dot u");
      CheckFinite(dot.v, what + ": dot v");
      d.dots.push_back({dot.cell, {dot.u, dot.v}});
    }
    frame.landmarks.push_back(std::move(d));
  }
  return frame;
}

// --- Image ----------------------------------------------------------------------------

ImageMessage::ImageMessage(const cv::Mat& image, std::uint64_t sequence,
                           std::int64_t device_time_ns, std::int64_t time_ns,
                           const std::string& camera_frame)
    : image_(image.isContinuous() ? image : image.clone()), camera_frame_(camera_frame) {
  if (image_.type() != CV_8UC1 && image_.type() != CV_16UC1)
    throw InputError("image message: expected an 8- or 16-bit grey image");
  msg_.header.stamp = ToStamp(time_ns);
  msg_.header.frame_id = Chars(camera_frame_);
  msg_.sequence_number = sequence;
  msg_.device_time_ns = device_time_ns;
  msg_.width = static_cast<std::uint32_t>(image_.cols);
  msg_.height = static_cast<std::uint32_t>(image_.rows);
  msg_.bits_per_pixel = image_.type() == CV_8UC1 ? 8 : 16;
  msg_.data._maximum = msg_.data._length =
      static_cast<std::uint32_t>(image_.total() * image_.elemSize());
  msg_.data._buffer = image_.data;
  msg_.data._release = false;
}

RosImageMessage::RosImageMessage(const cv::Mat& image, std::int64_t time_ns,
                                 const std::string& frame_id)
    : image_(image.isContinuous() ? image : image.clone()), frame_id_(frame_id) {
  if (image_.type() != CV_8UC1 && image_.type() != CV_16UC1 && image_.type() != CV_8UC3)
    throw InputError("ROS image message: expected an 8- or 16-bit grey or 8-bit BGR image");
  encoding_ = image_.type() == CV_8UC1 ? "mono8" : image_.type() == CV_16UC1 ? "mono16" : "bgr8";
  msg_.header.stamp = ToStamp(time_ns);
  msg_.header.frame_id = Chars(frame_id_);
  msg_.height = static_cast<std::uint32_t>(image_.rows);
  msg_.width = static_cast<std::uint32_t>(image_.cols);
  msg_.encoding = Chars(encoding_);
  msg_.is_bigendian = 0;
  msg_.step = static_cast<std::uint32_t>(image_.cols * image_.elemSize());
  msg_.data._maximum = msg_.data._length =
      static_cast<std::uint32_t>(image_.total() * image_.elemSize());
  msg_.data._buffer = image_.data;
  msg_.data._release = false;
}

RosCompressedImageMessage::RosCompressedImageMessage(const cv::Mat& image, int jpeg_quality,
                                                     std::int64_t time_ns,
                                                     const std::string& frame_id)
    : frame_id_(frame_id) {
  if (image.type() != CV_8UC1 && image.type() != CV_8UC3)
    throw InputError("ROS compressed image message: expected an 8-bit grey or BGR image");
  if (jpeg_quality < 1 || jpeg_quality > 100)
    throw InputError("ROS compressed image message: JPEG quality " + std::to_string(jpeg_quality) +
                     ", expected 1 to 100");
  if (!cv::imencode(".jpg", image, jpeg_, {cv::IMWRITE_JPEG_QUALITY, jpeg_quality}))
    throw InputError("ROS compressed image message: JPEG encoding failed");
  const std::string encoding = image.type() == CV_8UC1 ? "mono8" : "bgr8";
  format_ = encoding + "; jpeg compressed " + encoding;
  msg_.header.stamp = ToStamp(time_ns);
  msg_.header.frame_id = Chars(frame_id_);
  msg_.format = Chars(format_);
  msg_.data._maximum = msg_.data._length = static_cast<std::uint32_t>(jpeg_.size());
  msg_.data._buffer = jpeg_.data();
  msg_.data._release = false;
}

std::string RosCompressedJpeg(const sensor_msgs_msg_dds__CompressedImage_& msg) {
  const std::string format = msg.format ? msg.format : "";
  if (format.find("jpeg") == std::string::npos)
    throw InputError("compressed image: format '" + format +
                     "', expected JPEG ('jpeg' or "
                     "'<encoding>; jpeg compressed <encoding>')");
  const std::uint32_t n = msg.data._length;
  const unsigned char* b = msg.data._buffer;
  if (n < 4 || !b || b[0] != 0xFF || b[1] != 0xD8 || b[2] != 0xFF)
    throw InputError("compressed image: " + std::to_string(n) +
                     " bytes that do not start as a JPEG does (FF D8 FF)");
  return std::string(reinterpret_cast<const char*>(b), n);
}

CameraInfoMessage::CameraInfoMessage(const std::optional<CameraModel>& camera, int width_px,
                                     int height_px, std::int64_t time_ns,
                                     const std::string& frame_id)
    : frame_id_(frame_id) {
  msg_.header.stamp = ToStamp(time_ns);
  msg_.header.frame_id = Chars(frame_id_);
  msg_.width = static_cast<std::uint32_t>(camera ? camera->width_px : width_px);
  msg_.height = static_cast<std::uint32_t>(camera ? camera->height_px : height_px);
  if (camera) {
    const CameraModel& c = *camera;
    distortion_model_ =
        c.distortion_model == DistortionModel::kNone ? "plumb_bob" : ToString(c.distortion_model);
    const std::size_t n = c.distortion_model == DistortionModel::kRationalPolynomial ? 8 : 5;
    d_.assign(c.distortion.begin(), c.distortion.begin() + static_cast<long>(n));
    const double k[9] = {c.fx_px, c.skew_px, c.cx_px, 0, c.fy_px, c.cy_px, 0, 0, 1};
    const double p[12] = {c.fx_px, c.skew_px, c.cx_px, 0, 0, c.fy_px, c.cy_px, 0, 0, 0, 1, 0};
    std::copy(k, k + 9, msg_.k);
    std::copy(p, p + 12, msg_.p);
    const double r[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    std::copy(r, r + 9, msg_.r);
  }
  msg_.distortion_model = Chars(distortion_model_);
  msg_.d._maximum = msg_.d._length = static_cast<std::uint32_t>(d_.size());
  msg_.d._buffer = d_.data();
  msg_.d._release = false;
}

namespace {

CameraModel CameraFromFields(std::uint32_t width, std::uint32_t height, const double* k,
                             const dds_sequence_double& d, const char* model,
                             const std::string& source) {
  if (width == 0 || height == 0 || width > 16384 || height > 16384)
    throw InputError(source + ": image size " + std::to_string(width) + "x" +
                     std::to_string(height) + " (expected 1..16384 per side)");
  if (d._length > 14 || (d._length > 0 && !d._buffer))
    throw InputError(source + ": " + std::to_string(d._length) + " distortion coefficients");
  std::array<double, 9> K;
  std::copy(k, k + 9, K.begin());
  return MakeCameraModel(static_cast<int>(width), static_cast<int>(height), K,
                         std::vector<double>(d._buffer, d._buffer + d._length), model ? model : "",
                         source);
}

}  // namespace

CameraModel ParseCameraInfo(const sensor_msgs_msg_dds__CameraInfo_& msg,
                            const std::string& source) {
  if (msg.k[0] == 0.0 && msg.k[4] == 0.0)
    throw InputError(source + ": uncalibrated camera (K is zero)");
  return CameraFromFields(msg.width, msg.height, msg.k, msg.d, msg.distortion_model, source);
}

CameraModel ParseCalibrationResultCamera(const zenith_msgs_msg_dds__CalibrationResult_& msg) {
  const std::string source = "calibration result " + std::to_string(msg.request_id);
  if (!msg.ok) throw InputError(source + ": not a successful calibration");
  return CameraFromFields(msg.width, msg.height, msg.k, msg.d, msg.distortion_model, source);
}

cv::Mat ParseRosImage(const sensor_msgs_msg_dds__Image_& msg) {
  const std::string encoding = msg.encoding ? msg.encoding : "";
  struct Format {
    const char* name;
    int type;        // of the pixels as sent
    int conversion;  // to grey; -1: none
  };
  static const Format kFormats[] = {
      {"mono8", CV_8UC1, -1},
      {"8UC1", CV_8UC1, -1},
      {"mono16", CV_16UC1, -1},
      {"16UC1", CV_16UC1, -1},
      {"bgr8", CV_8UC3, cv::COLOR_BGR2GRAY},
      {"rgb8", CV_8UC3, cv::COLOR_RGB2GRAY},
      {"bgra8", CV_8UC4, cv::COLOR_BGRA2GRAY},
      {"rgba8", CV_8UC4, cv::COLOR_RGBA2GRAY},
      // ROS names the first row's colours, OpenCV the second's (as cv_bridge maps them).
      {"bayer_rggb8", CV_8UC1, cv::COLOR_BayerBG2GRAY},
      {"bayer_bggr8", CV_8UC1, cv::COLOR_BayerRG2GRAY},
      {"bayer_gbrg8", CV_8UC1, cv::COLOR_BayerGR2GRAY},
      {"bayer_grbg8", CV_8UC1, cv::COLOR_BayerGB2GRAY},
  };
  const Format* format = nullptr;
  for (const Format& f : kFormats)
    if (encoding == f.name) format = &f;
  if (!format)
    throw InputError("image sample: encoding '" + encoding +
                     "' (expected mono8, mono16, bgr8, rgb8, bgra8, rgba8 or bayer_*8)");
  if (msg.width == 0 || msg.height == 0 || msg.width > 16384 || msg.height > 16384)
    throw InputError("image sample: size " + std::to_string(msg.width) + "x" +
                     std::to_string(msg.height) + " (expected 1..16384 per side)");
  const std::size_t row_bytes = std::size_t{msg.width} * CV_ELEM_SIZE(format->type);
  if (msg.step < row_bytes || std::size_t{msg.step} * msg.height != msg.data._length ||
      !msg.data._buffer)
    throw InputError("image sample: " + std::to_string(msg.data._length) + " bytes, step " +
                     std::to_string(msg.step) + " for " + std::to_string(msg.width) + "x" +
                     std::to_string(msg.height) + " " + encoding + " (expected step >= " +
                     std::to_string(row_bytes) + " and step x height bytes)");
  const cv::Mat view(static_cast<int>(msg.height), static_cast<int>(msg.width), format->type,
                     msg.data._buffer, msg.step);
  cv::Mat grey;
  if (format->conversion >= 0) {
    cv::cvtColor(view, grey, format->conversion);
  } else {
    grey = view.clone();
    constexpr bool host_big_endian = __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__;
    if (format->type == CV_16UC1 && (msg.is_bigendian != 0) != host_big_endian) {
      for (int v = 0; v < grey.rows; ++v) {
        auto* row = grey.ptr<std::uint16_t>(v);
        for (int u = 0; u < grey.cols; ++u)
          row[u] = static_cast<std::uint16_t>((row[u] >> 8) | (row[u] << 8));
      }
    }
  }
  return grey;
}

cv::Mat ParseImage(const zenith_msgs_msg_dds__Image_& msg) {
  if (msg.bits_per_pixel != 8 && msg.bits_per_pixel != 16)
    throw InputError("image sample: bits_per_pixel " + std::to_string(msg.bits_per_pixel) +
                     " (expected 8 or 16)");
  if (msg.width == 0 || msg.height == 0 || msg.width > 16384 || msg.height > 16384)
    throw InputError("image sample: size " + std::to_string(msg.width) + "x" +
                     std::to_string(msg.height) + " (expected 1..16384 per side)");
  const std::size_t bytes = std::size_t{msg.width} * msg.height * (msg.bits_per_pixel / 8);
  if (msg.data._length != bytes)
    throw InputError("image sample: " + std::to_string(msg.data._length) + " bytes of data for " +
                     std::to_string(msg.width) + "x" + std::to_string(msg.height) + "x" +
                     std::to_string(msg.bits_per_pixel) + " bit (expected " +
                     std::to_string(bytes) + ")");
  const int type = msg.bits_per_pixel == 8 ? CV_8UC1 : CV_16UC1;
  return cv::Mat(static_cast<int>(msg.height), static_cast<int>(msg.width), type, msg.data._buffer)
      .clone();
}

// --- Calibration ------------------------------------------------------------------------

CalibrationRequest ParseCalibrationRequest(const zenith_msgs_msg_dds__CalibrationRequest_& msg) {
  CalibrationRequest r;
  r.request_id = msg.request_id;
  r.command = Text(msg.command);
  r.pattern = Text(msg.pattern);
  r.rows = msg.rows;
  r.cols = msg.cols;
  r.square_m = msg.square_m;
  r.views = msg.views;
  r.fix_aspect = msg.fix_aspect;
  r.k3 = msg.k3;
  return r;
}

CalibrationResultMessage::CalibrationResultMessage(const CalibrationOutcome& outcome)
    : outcome_(outcome), model_(ToString(outcome.camera.distortion_model)) {
  msg_.header.stamp = ToStamp(NowNs());
  msg_.header.frame_id = Chars(outcome_.camera.name);
  msg_.request_id = outcome_.request_id;
  msg_.ok = outcome_.ok;
  msg_.error = Chars(outcome_.error);
  msg_.views_used = static_cast<std::uint16_t>(outcome_.views_used);
  msg_.rms_px = outcome_.rms_px;
  msg_.width = static_cast<std::uint32_t>(outcome_.camera.width_px);
  msg_.height = static_cast<std::uint32_t>(outcome_.camera.height_px);
  const CameraModel& c = outcome_.camera;
  const double k[9] = {c.fx_px, c.skew_px, c.cx_px, 0, c.fy_px, c.cy_px, 0, 0, 1};
  for (int i = 0; i < 9; ++i) msg_.k[i] = k[i];
  if (outcome_.ok) {
    const int n = c.distortion_model == DistortionModel::kNone       ? 0
                  : c.distortion_model == DistortionModel::kPlumbBob ? 5
                                                                     : 8;
    d_.assign(c.distortion.begin(), c.distortion.begin() + n);
  }
  PointSequence(&msg_.d, d_);
  msg_.distortion_model = Chars(model_);
  msg_.calibration_file = Chars(outcome_.calibration_file);
}

}  // namespace zenith::messages

#include "zenith/camera/aravis_source.hpp"

#include <arv.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <sstream>
#include <thread>

#include "zenith/io/error.hpp"

namespace zenith::camera {

namespace {

using Clock = std::chrono::steady_clock;

// GError -> text, freeing it.
std::string Take(GError* error) {
  if (!error) return "";
  std::string message = error->message ? error->message : "unknown error";
  g_error_free(error);
  return message;
}

std::string NumberText(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

struct AravisSource::Device {
  ArvCamera* camera = nullptr;
  ArvStream* stream = nullptr;
  gulong control_lost_handler = 0;
  std::atomic<bool> control_lost{false};
  bool gv = false;
  std::string id;
  std::string address;

  static void OnControlLost(ArvDevice*, gpointer self) {
    static_cast<Device*>(self)->control_lost = true;
  }
  ~Device() {
    if (camera) {
      GError* error = nullptr;
      arv_camera_stop_acquisition(camera, &error);
      Take(error);
    }
    if (control_lost_handler && camera)
      g_signal_handler_disconnect(arv_camera_get_device(camera), control_lost_handler);
    if (stream) g_object_unref(stream);
    if (camera) g_object_unref(camera);
  }
};

std::vector<std::string> ListAravisCameras() {
  arv_update_device_list();
  std::vector<std::string> cameras;
  for (unsigned i = 0; i < arv_get_n_devices(); ++i) {
    const char* id = arv_get_device_id(i);
    const char* serial = arv_get_device_serial_nbr(i);
    const char* address = arv_get_device_address(i);
    cameras.push_back(std::string(id ? id : "?") + " (serial " + (serial ? serial : "?") +
                      ", address " + (address ? address : "?") + ")");
  }
  return cameras;
}

AravisSource::AravisSource(AravisOptions options) : options_(std::move(options)) {
  std::string why;
  if (!options_.IsValid(&why)) throw InputError("camera: " + why);
  Open();
}

AravisSource::~AravisSource() { Close(); }

void AravisSource::Open() {
  auto device = std::make_unique<Device>();
  // Which camera: by id, serial or address among those discovered; an address that
  // discovery missed is tried directly.
  arv_update_device_list();
  const std::string& wanted = options_.camera;
  for (unsigned i = 0; i < arv_get_n_devices() && device->id.empty(); ++i) {
    const char* id = arv_get_device_id(i);
    const char* serial = arv_get_device_serial_nbr(i);
    const char* address = arv_get_device_address(i);
    if (wanted.empty() || (id && wanted == id) || (serial && wanted == serial) ||
        (address && wanted == address)) {
      device->id = id ? id : "";
      device->address = address ? address : "";
    }
  }
  if (device->id.empty()) {
    std::string seen;
    for (const auto& c : ListAravisCameras()) seen += (seen.empty() ? "" : "; ") + c;
    throw InputError("camera '" + (wanted.empty() ? std::string("(any)") : wanted) +
                     "' not found (cameras seen: " + (seen.empty() ? "none" : seen) + ")");
  }
  GError* error = nullptr;
  device->camera = arv_camera_new(device->id.c_str(), &error);
  if (!device->camera)
    throw InputError("camera " + device->id + ": cannot open (" + Take(error) + ")");
  ArvCamera* camera = device->camera;
  device->gv = arv_camera_is_gv_device(camera);
  // Out-of-range values are refused (with the range) instead of written as they are.
  arv_camera_set_range_check_policy(camera, ARV_RANGE_CHECK_POLICY_ENABLE);

  // GenICam configuration, in the documented order. A rejected value names the feature
  // and what the camera allows.
  const auto check = [&](const std::string& feature, const std::string& value,
                         const std::string& allowed) {
    if (!error) return;
    const std::string reason = Take(error);
    error = nullptr;
    throw InputError("camera " + device->id + ": feature " + feature + " = " + value +
                     " rejected (" + reason + ")" +
                     (allowed.empty() ? "" : "; allowed " + allowed));
  };
  const auto float_range = [&](const char* feature,
                               void (*bounds)(ArvCamera*, double*, double*, GError**)) {
    double lo = 0, hi = 0;
    GError* e = nullptr;
    bounds(camera, &lo, &hi, &e);
    if (e) return std::string(feature) + ": " + Take(e);
    return NumberText(lo) + " to " + NumberText(hi);
  };
  const auto enumeration = [&](const char* feature) {
    guint n = 0;
    GError* e = nullptr;
    const char** entries =
        arv_camera_dup_available_enumerations_as_strings(camera, feature, &n, &e);
    std::string list;
    for (guint i = 0; entries && i < n; ++i) list += (i ? ", " : "") + std::string(entries[i]);
    g_free(entries);
    Take(e);
    return list;
  };
  arv_camera_set_pixel_format_from_string(camera, options_.pixel_format.c_str(), &error);
  check("PixelFormat", options_.pixel_format, enumeration("PixelFormat"));
  if (options_.region) {
    const auto& r = *options_.region;
    arv_camera_set_region(camera, r[0], r[1], r[2], r[3], &error);
    gint wmin = 0, wmax = 0, hmin = 0, hmax = 0;
    GError* e = nullptr;
    arv_camera_get_width_bounds(camera, &wmin, &wmax, &e);
    arv_camera_get_height_bounds(camera, &hmin, &hmax, &e);
    Take(e);
    check("Region",
          std::to_string(r[0]) + "," + std::to_string(r[1]) + "," + std::to_string(r[2]) + "x" +
              std::to_string(r[3]),
          "Width " + std::to_string(wmin) + " to " + std::to_string(wmax) + ", Height " +
              std::to_string(hmin) + " to " + std::to_string(hmax));
  }
  if (options_.binning) {
    arv_camera_set_binning(camera, *options_.binning, *options_.binning, &error);
    check("Binning", std::to_string(*options_.binning), "");
  }
  if (options_.exposure_us) {
    arv_camera_set_exposure_time(camera, *options_.exposure_us, &error);
    check("ExposureTime", NumberText(*options_.exposure_us),
          float_range("ExposureTime", arv_camera_get_exposure_time_bounds));
  }
  if (options_.gain) {
    arv_camera_set_gain(camera, *options_.gain, &error);
    check("Gain", NumberText(*options_.gain), float_range("Gain", arv_camera_get_gain_bounds));
  }
  if (options_.frame_rate_hz) {
    arv_camera_set_frame_rate(camera, *options_.frame_rate_hz, &error);
    check("AcquisitionFrameRate", NumberText(*options_.frame_rate_hz),
          float_range("AcquisitionFrameRate", arv_camera_get_frame_rate_bounds));
  }
  if (options_.trigger_mode == "Off") {
    arv_camera_clear_triggers(camera, &error);
    check("TriggerMode", "Off", "");
  } else if (options_.trigger_mode == "On") {
    arv_camera_set_trigger(camera, options_.trigger_source.c_str(), &error);
    check("TriggerSource", options_.trigger_source, enumeration("TriggerSource"));
  }
  if (options_.strobe) {
    const auto& s = *options_.strobe;
    for (const auto& [feature, value] :
         {std::pair<const char*, const std::string*>{"LineSelector", &s.line},
          {"LineMode", &s.mode},
          {"LineSource", &s.source}}) {
      arv_camera_set_string(camera, feature, value->c_str(), &error);
      check(feature, *value, enumeration(feature));
    }
  }
  for (const auto& [feature, value] : options_.features) {
    // Typed by what the feature is: a number where the camera has a number.
    ArvGcNode* node = arv_device_get_feature(arv_camera_get_device(camera), feature.c_str());
    if (!node) throw InputError("camera " + device->id + ": no feature '" + feature + "'");
    arv_device_set_features_from_string(arv_camera_get_device(camera),
                                        (feature + "=" + value).c_str(), &error);
    check(feature, value, "");
  }

  if (device->gv) {
    if (options_.packet_size > 0) {
      arv_camera_gv_set_packet_size(camera, options_.packet_size, &error);
      check("GevSCPSPacketSize", std::to_string(options_.packet_size), "");
    } else {
      arv_camera_gv_auto_packet_size(camera, &error);
      Take(error);  // keeps the current size when negotiation fails
      error = nullptr;
    }
    const bool loopback = device->address.rfind("127.", 0) == 0;
    const bool packet_socket =
        options_.packet_socket == "on" || (options_.packet_socket == "auto" && !loopback);
    arv_camera_gv_set_stream_options(camera, packet_socket
                                                 ? ARV_GV_STREAM_OPTION_NONE
                                                 : ARV_GV_STREAM_OPTION_PACKET_SOCKET_DISABLED);
  }
  device->stream = arv_camera_create_stream(camera, nullptr, nullptr, &error);
  if (!device->stream)
    throw InputError("camera " + device->id + ": cannot create the stream (" + Take(error) + ")");
  if (device->gv) {
    g_object_set(device->stream, "packet-resend",
                 options_.packet_resend ? ARV_GV_STREAM_PACKET_RESEND_ALWAYS
                                        : ARV_GV_STREAM_PACKET_RESEND_NEVER,
                 "packet-timeout", static_cast<guint>(options_.packet_timeout_ms * 1000),
                 "frame-retention", static_cast<guint>(options_.frame_retention_ms * 1000),
                 nullptr);
    if (options_.socket_buffer_bytes > 0)
      g_object_set(device->stream, "socket-buffer", ARV_GV_STREAM_SOCKET_BUFFER_FIXED,
                   "socket-buffer-size", options_.socket_buffer_bytes, nullptr);
  }
  const guint payload = arv_camera_get_payload(camera, &error);
  check("PayloadSize", "(read)", "");
  for (int i = 0; i < options_.buffers; ++i)
    arv_stream_push_buffer(device->stream, arv_buffer_new_allocate(payload));
  device->control_lost_handler = g_signal_connect(arv_camera_get_device(camera), "control-lost",
                                                  G_CALLBACK(Device::OnControlLost), device.get());
  arv_camera_start_acquisition(camera, &error);
  check("AcquisitionStart", "(command)", "");

  std::lock_guard<std::mutex> lock(statistics_mutex_);
  device_ = std::move(device);
  statistics_.connected = true;
  last_frame_ = Clock::now();
}

void AravisSource::Close() {
  std::lock_guard<std::mutex> lock(statistics_mutex_);
  if (!device_) return;
  // Keep this connection's counts in the totals.
  guint64 completed = 0, failures = 0, underruns = 0;
  arv_stream_get_statistics(device_->stream, &completed, &failures, &underruns);
  base_failed_ += failures;
  base_underruns_ += underruns;
  if (device_->gv) {
    base_resend_requests_ +=
        arv_stream_get_info_uint64_by_name(device_->stream, "n_resend_requests");
    base_resent_ += arv_stream_get_info_uint64_by_name(device_->stream, "n_resent_packets");
    base_missing_ += arv_stream_get_info_uint64_by_name(device_->stream, "n_missing_packets");
  }
  device_.reset();
  statistics_.connected = false;
}

cv::Mat AravisSource::TakePoolImage(int width, int height, int type) {
  // A pooled image nobody else holds any more is reused: no allocation per frame once the
  // consumers keep up.
  for (auto& m : image_pool_) {
    if (m.u && m.u->refcount == 1 && m.rows == height && m.cols == width && m.type() == type)
      return m;
  }
  cv::Mat fresh(height, width, type);
  if (image_pool_.size() < static_cast<std::size_t>(options_.buffers) * 2)
    image_pool_.push_back(fresh);
  return fresh;
}

std::optional<Frame> AravisSource::Next() {
  const auto now = Clock::now();
  if (!device_) {
    if (now < next_attempt_) {
      std::this_thread::sleep_for(
          std::min<Clock::duration>(next_attempt_ - now, std::chrono::milliseconds(100)));
      return std::nullopt;
    }
    try {
      Open();
      backoff_s_ = 0.0;
      std::lock_guard<std::mutex> lock(statistics_mutex_);
      ++statistics_.reconnects;
    } catch (const InputError& e) {
      backoff_s_ = std::clamp(backoff_s_ * 2, options_.reconnect_min_s, options_.reconnect_max_s);
      next_attempt_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                         std::chrono::duration<double>(backoff_s_));
      std::lock_guard<std::mutex> lock(statistics_mutex_);
      statistics_.last_error = e.what();
      return std::nullopt;
    }
  }
  const auto lost = [&](const std::string& why) {
    Close();
    backoff_s_ = 0.0;
    next_attempt_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                       std::chrono::duration<double>(options_.reconnect_min_s));
    std::lock_guard<std::mutex> lock(statistics_mutex_);
    statistics_.last_error = why;
  };
  const auto timeout = std::chrono::duration<double>(options_.frame_timeout_s);
  while (Clock::now() - last_frame_ < timeout) {
    if (device_->control_lost) {
      lost("control of camera " + device_->id + " lost");
      return std::nullopt;
    }
    ArvBuffer* buffer = arv_stream_timeout_pop_buffer(device_->stream, 50000);  // 50 ms
    if (!buffer) continue;
    std::optional<Frame> frame;
    if (arv_buffer_get_status(buffer) == ARV_BUFFER_STATUS_SUCCESS) {
      size_t size = 0;
      const auto* data = static_cast<const std::uint8_t*>(arv_buffer_get_image_data(buffer, &size));
      const int width = arv_buffer_get_image_width(buffer);
      const int height = arv_buffer_get_image_height(buffer);
      const ArvPixelFormat format = arv_buffer_get_image_pixel_format(buffer);
      const bool mono8 = format == ARV_PIXEL_FORMAT_MONO_8;
      const bool mono16 = format == ARV_PIXEL_FORMAT_MONO_10 ||
                          format == ARV_PIXEL_FORMAT_MONO_12 ||
                          format == ARV_PIXEL_FORMAT_MONO_14 || format == ARV_PIXEL_FORMAT_MONO_16;
      const std::size_t bytes_per_pixel = mono8 ? 1 : 2;
      if (data && width > 0 && height > 0 && (mono8 || mono16) &&
          size >= static_cast<std::size_t>(width) * height * bytes_per_pixel) {
        Frame f;
        f.image = TakePoolImage(width, height, mono8 ? CV_8UC1 : CV_16UC1);
        const std::size_t stride = size / static_cast<std::size_t>(height);
        for (int y = 0; y < height; ++y)
          std::memcpy(f.image.ptr(y), data + y * stride, width * bytes_per_pixel);
        f.sequence = sequence_++;
        f.device_frame_id = arv_buffer_get_frame_id(buffer);
        f.device_time_ns = static_cast<std::int64_t>(arv_buffer_get_timestamp(buffer));
        f.host_time_ns = static_cast<std::int64_t>(arv_buffer_get_system_timestamp(buffer));
        f.origin = device_->id;
        frame = std::move(f);
      } else {
        std::lock_guard<std::mutex> lock(statistics_mutex_);
        ++statistics_.failed;
        statistics_.last_error = "frame of an unsupported pixel format or size";
      }
    }
    arv_stream_push_buffer(device_->stream, buffer);
    if (frame) {
      last_frame_ = Clock::now();
      std::lock_guard<std::mutex> lock(statistics_mutex_);
      ++statistics_.completed;
      return frame;
    }
  }
  // Free running and silent for a whole timeout: the camera is gone (or stuck).
  if (options_.trigger_mode != "On") {
    lost("no frame from camera " + device_->id + " for " + NumberText(options_.frame_timeout_s) +
         " s");
  } else {
    last_frame_ = Clock::now();  // triggered: silence is normal
  }
  return std::nullopt;
}

std::string AravisSource::Describe() const {
  return "Aravis camera " +
         (options_.camera.empty() ? std::string("(first found)") : options_.camera) + ", " +
         options_.pixel_format;
}

StreamStatistics AravisSource::Statistics() const {
  std::lock_guard<std::mutex> lock(statistics_mutex_);
  StreamStatistics s = statistics_;
  s.failed += base_failed_;
  s.underruns = base_underruns_;
  s.resend_requests = base_resend_requests_;
  s.resent = base_resent_;
  s.missing = base_missing_;
  if (device_) {
    guint64 completed = 0, failures = 0, underruns = 0;
    arv_stream_get_statistics(device_->stream, &completed, &failures, &underruns);
    s.failed += failures;
    s.underruns += underruns;
    if (device_->gv) {
      s.resend_requests += arv_stream_get_info_uint64_by_name(device_->stream, "n_resend_requests");
      s.resent += arv_stream_get_info_uint64_by_name(device_->stream, "n_resent_packets");
      s.missing += arv_stream_get_info_uint64_by_name(device_->stream, "n_missing_packets");
    }
  }
  return s;
}

}  // namespace zenith::camera

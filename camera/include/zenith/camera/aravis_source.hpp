// Cameras through Aravis: GigE Vision and USB3 Vision.
//
// Opens a camera by Aravis id ("Aravis-GV01"), serial number or IP address, applies the
// GenICam configuration in a fixed order (pixel format, region, binning, exposure, gain,
// frame rate, trigger, the strobe line that drives the IR illuminator, then any extra
// features in the order given), and streams into a pool of buffers reused frame after
// frame. Mono8 gives 8-bit frames; Mono10/12/14/16 (unpacked) 16-bit frames holding the
// sensor's values. Every frame carries the camera's timestamp and the host's.
//
// GigE streams are tuned: packet size negotiated (or fixed), packet resend, a fixed socket
// buffer, the packet socket off on loopback (Aravis's packet socket sees nothing there).
//
// Faults: a camera that disappears (control lost, cable pulled, process killed) is
// reported in the statistics and reopened with exponential back-off; frames resume
// without restarting the process. Incomplete frames are counted, never passed on. A
// feature value the camera rejects is an InputError naming the feature and its range.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "zenith/camera/aravis_options.hpp"
#include "zenith/camera/frame_source.hpp"

namespace zenith::camera {

struct StreamStatistics {
  std::uint64_t completed = 0;        // frames passed on
  std::uint64_t failed = 0;           // incomplete or corrupt frames, dropped
  std::uint64_t underruns = 0;        // frames lost for want of a free buffer
  std::uint64_t resend_requests = 0;  // GigE: packets asked for again
  std::uint64_t resent = 0;           // GigE: packets that came back on request
  std::uint64_t missing = 0;          // GigE: packets never received
  std::uint64_t reconnects = 0;
  bool connected = false;
  std::string last_error;
};

// The cameras Aravis sees now: "id (serial, address)" each.
std::vector<std::string> ListAravisCameras();

class AravisSource final : public FrameSource {
 public:
  // Opens, configures and starts streaming. Throws InputError when the camera is not
  // found (listing those that are), or rejects a feature value.
  explicit AravisSource(AravisOptions options);
  ~AravisSource() override;
  AravisSource(const AravisSource&) = delete;
  AravisSource& operator=(const AravisSource&) = delete;

  // The next complete frame; nullopt when none came within frame_timeout_s (then the
  // camera is reopened in the background of the following calls).
  std::optional<Frame> Next() override;
  bool Ended() const override { return false; }
  std::string Describe() const override;
  StreamStatistics Statistics() const;

 private:
  struct Device;  // Aravis objects of one connection
  void Open();
  void Close();
  cv::Mat TakePoolImage(int width, int height, int type);

  AravisOptions options_;
  std::unique_ptr<Device> device_;
  std::vector<cv::Mat> image_pool_;
  std::uint64_t sequence_ = 0;
  std::chrono::steady_clock::time_point last_frame_;
  std::chrono::steady_clock::time_point next_attempt_;
  double backoff_s_ = 0.0;
  mutable std::mutex statistics_mutex_;
  StreamStatistics statistics_;
  std::uint64_t base_failed_ = 0, base_underruns_ = 0, base_resend_requests_ = 0, base_resent_ = 0,
                base_missing_ = 0;
};

}  // namespace zenith::camera

// How an Aravis camera is configured (the `aravis` section of a camera config): the
// GenICam features applied at every (re)connection, the stream's tuning and the fault
// handling.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace zenith::camera {

struct AravisOptions {
  std::string camera;  // id, serial number or IP address; empty: the first camera found
  // GenICam configuration, applied in this order; unset values are left as they are.
  std::string pixel_format = "Mono8";        // Mono8, Mono10, Mono12, Mono14, Mono16
  std::optional<std::array<int, 4>> region;  // x, y, width, height (px)
  std::optional<int> binning;                // same in x and y
  std::optional<double> exposure_us;
  std::optional<double> gain;
  std::optional<double> frame_rate_hz;
  std::string trigger_mode;    // "" (leave), "Off" (free running) or "On"
  std::string trigger_source;  // with On: Software, Line0, ...
  struct Strobe {
    std::string line;                       // LineSelector, e.g. Line1
    std::string mode = "Output";            // LineMode
    std::string source = "ExposureActive";  // LineSource
  };
  std::optional<Strobe> strobe;
  std::vector<std::pair<std::string, std::string>> features;  // name, value: applied last
  // Stream.
  int buffers = 8;                     // the pool
  int packet_size = 0;                 // GigE: 0 negotiates the largest that passes
  int socket_buffer_bytes = 8 << 20;   // GigE: fixed receive buffer; 0 lets Aravis size it
  bool packet_resend = true;           // GigE
  int packet_timeout_ms = 20;          // GigE: wait for a missing packet before asking again
  int frame_retention_ms = 200;        // GigE: give up on an incomplete frame after this
  std::string packet_socket = "auto";  // GigE: auto (off on loopback), on, off
  // Faults.
  double frame_timeout_s = 1.0;  // no frame for this long (free running): camera lost
  double reconnect_min_s = 0.1;  // back-off between attempts to reopen, doubling ...
  double reconnect_max_s = 2.0;  // ... up to this

  bool IsValid(std::string* why) const;
};

// The `aravis` section of a camera config (YAML), or the whole document when it has no
// such section; throws InputError naming the file, line and key.
AravisOptions ParseAravisOptions(const std::string& yaml_text, const std::string& source_name);

}  // namespace zenith::camera

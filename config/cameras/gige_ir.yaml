# A GigE Vision (or USB3 Vision) ceiling camera through Aravis, for CameraComponent's
# camera_config. Applied in this order: pixel format, region, binning, exposure, gain,
# frame rate, trigger, strobe line, then `features` in the order given. Leave out what the
# camera should keep. A value the camera refuses stops activation with the feature's name
# and range.
aravis:
  camera: ""                # Aravis id, serial number or IP address; "" = the first camera
  pixel_format: Mono8       # Mono8, or Mono10/12/14/16 (unpacked) for 16-bit frames
  region: [0, 0, 640, 480]  # x, y, width, height
  exposure_us: 800          # short: the retro-reflective dots are bright under the IR light
  gain: 0
  frame_rate_hz: 30
  trigger_mode: "Off"       # free running; "On" with trigger_source: Line0 / Software
  strobe:                   # the output line that fires the IR illuminator
    line: Line1
    mode: Output
    source: ExposureActive
  features: []              # e.g. [{BlackLevel: 0}, {GevSCPD: 0}]
  # Stream (GigE): 0 negotiates the largest packet that passes (jumbo frames: MTU 9000)
  packet_size: 0
  socket_buffer_bytes: 8388608   # needs net.core.rmem_max at least this large
  packet_resend: true
  packet_socket: auto            # off on loopback; on needs CAP_NET_RAW
  buffers: 8
  frame_timeout_s: 1.0           # no frame this long: the camera is lost and reopened
  reconnect_min_s: 0.1
  reconnect_max_s: 2.0

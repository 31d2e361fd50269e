// libFuzzer target: the converters from DDS samples, on samples made the way a garbage
// sample from the wire reaches them: arbitrary bytes, checked by Cyclone DDS's own CDR
// normalisation (what its readers do with what arrives), deserialized, then converted.
// The first byte picks the type. A bad sample must end in InputError, nothing else.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsi/q_protocol.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <vector>

#include "zenith/dds/types.hpp"
#include "zenith/io/error.hpp"
#include "zenith/messages/messages.hpp"

namespace {

struct Target {
  const dds_topic_descriptor_t* descriptor;
  std::function<void(const void*)> convert;
};

template <typename T>
Target Of(const dds_topic_descriptor_t& descriptor, void (*convert)(const T&)) {
  return {&descriptor, [convert](const void* sample) { convert(*static_cast<const T*>(sample)); }};
}

const std::vector<Target>& Targets() {
  namespace m = zenith::messages;
  static const std::vector<Target> targets = {
      Of<zenith_msgs_msg_dds__LandmarkMap_>(zenith_msgs_msg_dds__LandmarkMap__desc,
                                            [](const auto& s) { (void)m::ParseMap(s); }),
      Of<zenith_msgs_msg_dds__LandmarkObservations_>(
          zenith_msgs_msg_dds__LandmarkObservations__desc,
          [](const auto& s) { (void)m::ParseObservations(s); }),
      Of<zenith_msgs_msg_dds__Image_>(zenith_msgs_msg_dds__Image__desc,
                                      [](const auto& s) { (void)m::ParseImage(s); }),
      Of<sensor_msgs_msg_dds__Image_>(sensor_msgs_msg_dds__Image__desc,
                                      [](const auto& s) { (void)m::ParseRosImage(s); }),
      Of<sensor_msgs_msg_dds__CompressedImage_>(
          sensor_msgs_msg_dds__CompressedImage__desc,
          [](const auto& s) { (void)m::RosCompressedJpeg(s); }),
      Of<sensor_msgs_msg_dds__CameraInfo_>(
          sensor_msgs_msg_dds__CameraInfo__desc,
          [](const auto& s) { (void)m::ParseCameraInfo(s, "fuzz camera_info"); }),
      Of<tf2_msgs_msg_dds__TFMessage_>(
          tf2_msgs_msg_dds__TFMessage__desc,
          [](const auto& s) { (void)m::ParseTransform(s, "base_link", "camera", "fuzz tf"); }),
      Of<zenith_msgs_msg_dds__CalibrationRequest_>(
          zenith_msgs_msg_dds__CalibrationRequest__desc,
          [](const auto& s) { (void)m::ParseCalibrationRequest(s); }),
      Of<zenith_msgs_msg_dds__CalibrationResult_>(
          zenith_msgs_msg_dds__CalibrationResult__desc,
          [](const auto& s) { (void)m::ParseCalibrationResultCamera(s); }),
  };
  return targets;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 5 || size > (1u << 20)) return 0;
  const Target& target = Targets()[data[0] % Targets().size()];
  // CDR after the 4-byte encapsulation header, as a reader gets it; normalised in place.
  std::vector<char> cdr(data + 1, data + size);
  std::uint32_t offset = 0;
  if (!dds_stream_normalize_data(cdr.data(), &offset, static_cast<std::uint32_t>(cdr.size()), false,
                                 CDR_ENC_VERSION_1, target.descriptor->m_ops))
    return 0;  // Cyclone drops it before any reader sees it
  dds_istream_t in;
  dds_istream_init(&in, static_cast<std::uint32_t>(cdr.size()), cdr.data(), CDR_ENC_VERSION_1);
  void* sample = std::calloc(1, target.descriptor->m_size);
  dds_stream_read(&in, static_cast<char*>(sample), target.descriptor->m_ops);
  dds_istream_fini(&in);
  try {
    target.convert(sample);
  } catch (const zenith::InputError&) {
  }
  dds_stream_free_sample(sample, target.descriptor->m_ops);
  std::free(sample);
  return 0;
}

// libFuzzer target: the detector on arbitrary bytes as an image. The first four bytes pick
// the size (width, height: 1 to 640 x 1 to 480) and the depth (8- or 16-bit); the rest
// are the pixels, repeated to fill the image. Any outcome but a crash, a sanitizer report
// or an exception other than InputError is fine.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <opencv2/core.hpp>

#include "zenith/detect/detector.hpp"
#include "zenith/io/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 5) return 0;
  const int width = 1 + (data[0] | (data[1] & 0x01) << 8) % 640;
  const int height = 1 + (data[2] | (data[3] & 0x01) << 8) % 480;
  const bool sixteen_bit = data[1] & 0x80;
  const std::uint8_t* pixels = data + 4;
  const std::size_t pixel_bytes = size - 4;
  cv::Mat image(height, width, sixteen_bit ? CV_16UC1 : CV_8UC1);
  std::uint8_t* out = image.data;
  const std::size_t total = image.total() * image.elemSize();
  for (std::size_t i = 0; i < total; ++i) out[i] = pixels[i % pixel_bytes];
  static const zenith::detect::Detector detector;
  try {
    (void)detector.Detect(image);
  } catch (const zenith::InputError&) {
  }
  return 0;
}

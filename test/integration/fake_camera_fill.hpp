// Filling a buffer of Aravis's fake camera with an 8-bit image, shared by the in-process
// fake camera of aravis_test.cpp and the fake_ceiling_camera process.
#pragma once

#include <arv.h>

#include <cstdint>
#include <cstring>
#include <opencv2/core.hpp>

namespace zenith::test {

// Copies `image` (CV_8UC1) into the buffer the fill callback gets: as is for 8-bit
// formats, times 256 for Mono16. Does nothing when the sizes differ.
inline void FillFakeCameraBuffer(ArvBuffer* buffer, ArvPixelFormat format, const cv::Mat& image) {
  // In the fill callback the image is reached through arv_buffer_get_image_data, whose
  // size is not filled in yet (0, as arv_buffer_get_data's): the buffer holds the
  // camera's payload, width x height x bytes per pixel.
  size_t size = 0;
  auto* pixels =
      static_cast<std::uint8_t*>(const_cast<void*>(arv_buffer_get_image_data(buffer, &size)));
  const int w = arv_buffer_get_image_width(buffer), h = arv_buffer_get_image_height(buffer);
  if (!pixels || w != image.cols || h != image.rows) return;
  if (format == ARV_PIXEL_FORMAT_MONO_16) {
    cv::Mat wide(h, w, CV_16UC1, pixels);
    image.convertTo(wide, CV_16UC1, 256.0);
  } else {
    std::memcpy(pixels, image.data, std::size_t(w) * h);
  }
}

}  // namespace zenith::test

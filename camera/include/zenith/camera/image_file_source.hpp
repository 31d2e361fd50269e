// Frames from image files, and the one reader of an image file as a grey frame.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "zenith/camera/frame_source.hpp"

namespace zenith::camera {

// Reads image files in order (PNG, JPEG, PGM, TIFF; 8 or 16 bit; grey or colour, colour
// is converted to grey); with `repeat`, starts again after the last one.
class ImageFileSource final : public FrameSource {
 public:
  explicit ImageFileSource(std::vector<std::string> paths, bool repeat = false);
  std::optional<Frame> Next() override;
  bool Ended() const override { return !repeat_ && next_ >= paths_.size(); }
  std::string Describe() const override;

 private:
  std::vector<std::string> paths_;
  bool repeat_ = false;
  std::size_t next_ = 0;
};

// Reads one image file as a grey 8- or 16-bit frame. Throws InputError naming the file
// when it is missing, corrupt, empty or of an unsupported depth.
cv::Mat ReadGreyImage(const std::string& path);

}  // namespace zenith::camera

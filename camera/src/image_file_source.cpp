#include "zenith/camera/image_file_source.hpp"

#include <chrono>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "zenith/io/error.hpp"

namespace zenith::camera {

cv::Mat ReadGreyImage(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error))
    throw InputError(path + ": no such image file");
  cv::Mat image;
  try {
    image = cv::imread(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
  } catch (const cv::Exception& e) {
    throw InputError(path + ": cannot decode image (" + e.what() + ")");
  }
  if (image.empty())
    throw InputError(path + ": cannot read image (missing, corrupt or not an image)");
  if (image.channels() == 3) {
    cv::cvtColor(image, image, cv::COLOR_BGR2GRAY);
  } else if (image.channels() == 4) {
    cv::cvtColor(image, image, cv::COLOR_BGRA2GRAY);
  } else if (image.channels() != 1) {
    throw InputError(path + ": expected a grey or colour image, got " +
                     std::to_string(image.channels()) + " channels");
  }
  if (image.depth() != CV_8U && image.depth() != CV_16U) {
    throw InputError(path + ": expected 8- or 16-bit pixels");
  }
  return image;
}

ImageFileSource::ImageFileSource(std::vector<std::string> paths, bool repeat)
    : paths_(std::move(paths)), repeat_(repeat) {}

std::optional<Frame> ImageFileSource::Next() {
  if (paths_.empty() || (!repeat_ && next_ >= paths_.size())) return std::nullopt;
  const std::string& path = paths_[next_ % paths_.size()];
  Frame frame;
  frame.sequence = next_++;
  frame.origin = path;
  frame.image = ReadGreyImage(path);
  frame.host_time_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                           std::chrono::system_clock::now().time_since_epoch())
                           .count();
  return frame;
}

std::string ImageFileSource::Describe() const {
  return "image files (" + std::to_string(paths_.size()) + ")";
}

}  // namespace zenith::camera
